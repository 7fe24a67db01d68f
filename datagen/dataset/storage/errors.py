"""The errors of a path that is not a readable dataset, or of one of its shards."""


class DatasetError(ValueError):
    """A path that is not a readable dataset (no such folder, no shards, an interrupted build, an unreadable
    ``dataset.json``), or one of its shards that is missing, corrupt or altered: bad input, named."""


class CorruptShardError(DatasetError, OSError):
    """A shard that cannot be read (truncated, not Parquet, a page whose checksum fails) or whose bytes are
    not those ``dataset.json`` lists."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: corrupt or truncated Parquet shard: {reason}")
        self.path = path


class MissingShardError(DatasetError, FileNotFoundError):
    """A shard listed by ``dataset.json`` (or read before) that is not there."""

    def __init__(self, path: str):
        super().__init__(f"{path}: shard missing")
        self.path = path
