"""``datagen`` whose build holds every part after the first ``DATAGEN_TEST_FREE_PARTS`` (default 2) until
the file ``DATAGEN_TEST_RELEASE`` exists: the interruption tests of test_runner stop a build at a known
point, after exactly those parts and before any other, whatever the machine's load.

Run as ``python tests/held_build.py build ...``. Each part takes a ticket (an exclusively created file
next to the release file) when a worker starts it; the workers run this module's ``held_run_part``,
which joblib sends them by reference, so they import this module too (the tests put its folder on
``PYTHONPATH``)."""
import os
import sys
import time
from pathlib import Path

from datagen.cli import main
from datagen.dataset import runner

_run_part = runner.run_part


def _ticket(folder: Path) -> int:
    """The number of parts started before this one, across the workers."""
    k = 0
    while True:
        try:
            os.close(os.open(folder / f"ticket-{k:05d}", os.O_CREAT | os.O_EXCL))
            return k
        except FileExistsError:
            k += 1


def held_run_part(part, *args, release=None, free=None, **kwargs):
    """``runner.run_part``, held unless ``free`` parts (default ``DATAGEN_TEST_FREE_PARTS`` or 2) started
    before it, until ``release`` (default ``DATAGEN_TEST_RELEASE``) exists. In-process builds pass both
    (``functools.partial``): joblib may reuse workers started before the test set its environment."""
    release = Path(release or os.environ["DATAGEN_TEST_RELEASE"])
    free = int(os.environ.get("DATAGEN_TEST_FREE_PARTS", "2")) if free is None else free
    if _ticket(release.parent) >= free:
        while not release.exists():
            time.sleep(0.01)
    return _run_part(part, *args, **kwargs)


if __name__ == "__main__":
    import held_build  # by its module name, not __main__, so that workers import it

    runner.run_part = held_build.held_run_part
    sys.exit(main(sys.argv[1:]))
