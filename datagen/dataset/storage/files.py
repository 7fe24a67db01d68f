"""Filesystems and atomic writes: a local path or URL as a pyarrow filesystem, small text files, listings,
hashes, and the temporaries an interrupted write leaves behind.

Every write goes to a hidden temporary name in the same folder and is renamed into place, so a reader
never sees half a file.
"""
from __future__ import annotations

import hashlib
import os
import posixpath
import uuid

import pyarrow as pa
import pyarrow.fs as pafs


def resolve(path_or_uri) -> tuple[pafs.FileSystem, str, str]:
    """``(filesystem, path in it, prefix for messages)`` of a local path or URL.

    URLs go to :meth:`pyarrow.fs.FileSystem.from_uri` (s3, gs, hdfs, file) and otherwise to fsspec (any
    scheme it knows: memory, hf, az...), wrapped as a pyarrow filesystem."""
    s = os.fspath(path_or_uri)
    if "://" not in s:
        return pafs.LocalFileSystem(), os.path.abspath(s).replace(os.sep, "/"), ""
    scheme = s.split("://", 1)[0]
    try:
        fs, path = pafs.FileSystem.from_uri(s)
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError, ValueError):
        import fsspec  # a dependency of the s3/gcs extras and of datasets

        ffs, path = fsspec.core.url_to_fs(s)
        fs = pafs.PyFileSystem(pafs.FSSpecHandler(ffs))
    if isinstance(fs, pafs.LocalFileSystem):
        return fs, path, ""
    return fs, path.rstrip("/"), f"{scheme}://"


def user_path(prefix: str, path: str) -> str:
    """A path as the user would write it: the URL scheme restored."""
    return prefix + path.lstrip("/") if prefix else path


def join(*parts: str) -> str:
    return posixpath.join(*parts)


def write_bytes(fs: pafs.FileSystem, path: str, data: bytes) -> None:
    """Atomically: a temporary name in the same folder, then a rename."""
    fs.create_dir(posixpath.dirname(path) or ".", recursive=True)
    tmp = tmp_name(path)
    try:
        with fs.open_output_stream(tmp) as f:
            f.write(data)
        fs.move(tmp, path)
    except BaseException:
        delete_quietly(fs, tmp)
        raise


def tmp_name(path: str) -> str:
    head, name = posixpath.split(path)
    return posixpath.join(head, f".{name}.{uuid.uuid4().hex}.tmp")  # hidden: no reader or glob picks it up


def delete_quietly(fs: pafs.FileSystem, path: str) -> None:
    try:
        fs.delete_file(path)
    except (OSError, pa.ArrowException):
        pass


def write_text(path_or_uri, text: str) -> None:
    """Write a small text file atomically (temporary name, then rename), creating folders."""
    fs, path, _ = resolve(path_or_uri)
    write_bytes(fs, path, text.encode())


def read_text(path_or_uri) -> str:
    fs, path, prefix = resolve(path_or_uri)
    try:
        return read_text_in(fs, path)
    except FileNotFoundError:
        raise FileNotFoundError(f"{user_path(prefix, path)}: no such file") from None


def read_text_in(fs: pafs.FileSystem, path: str) -> str:
    with fs.open_input_stream(path) as f:
        return f.read().decode()


def exists(path_or_uri) -> bool:
    fs, path, _ = resolve(path_or_uri)
    return exists_in(fs, path)


def exists_in(fs: pafs.FileSystem, *parts: str) -> bool:
    return fs.get_file_info(join(*parts)).type != pafs.FileType.NotFound


def is_file(path_or_uri) -> bool:
    fs, path, _ = resolve(path_or_uri)
    return fs.get_file_info(path).type == pafs.FileType.File


def listdir(path_or_uri) -> list[str]:
    """Sorted names in a folder ([] if it does not exist)."""
    fs, path, _ = resolve(path_or_uri)
    return sorted(i.base_name for i in fs.get_file_info(pafs.FileSelector(path, allow_not_found=True)))


def remove_tree(path_or_uri) -> None:
    """Delete a folder and everything in it, or a file; nothing if it does not exist."""
    fs, path, _ = resolve(path_or_uri)
    kind = fs.get_file_info(path).type
    if kind == pafs.FileType.Directory:
        fs.delete_dir(path)
    elif kind != pafs.FileType.NotFound:
        fs.delete_file(path)


def sha256_file(path_or_uri, filesystem: pafs.FileSystem | None = None) -> str:
    """Hex sha256 of a file's bytes (local path, URL, or a path in ``filesystem``)."""
    if filesystem is None:
        filesystem, path_or_uri, _ = resolve(path_or_uri)
    h = hashlib.sha256()
    with filesystem.open_input_stream(path_or_uri) as f:
        while chunk := f.read(8 * 2**20):
            h.update(chunk)
    return h.hexdigest()


def remove_temporaries(out) -> list[str]:
    """Delete the temporary files an interrupted build left in ``out``, ``out/data`` and ``out/.build``
    (a SIGKILL skips the writers' cleanup); returns their paths."""
    fs, root, prefix = resolve(out)
    removed = []
    for folder in (root, join(root, "data"), join(root, ".build")):
        for info in list_files(fs, folder):
            if info.base_name.startswith(".") and info.base_name.endswith(".tmp"):
                delete_quietly(fs, info.path)
                removed.append(user_path(prefix, info.path))
    return removed


def list_files(fs: pafs.FileSystem, folder: str) -> list[pafs.FileInfo]:
    infos = fs.get_file_info(pafs.FileSelector(folder, allow_not_found=True))
    return sorted((i for i in infos if i.type == pafs.FileType.File), key=lambda i: i.base_name)
