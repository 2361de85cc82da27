"""No tracked file names an absolute path of one machine (a work tree, a home or a temporary folder).

Such a path works only where it was written: a test that reads it passes on the author's machine and
skips or fails everywhere else, a document that cites it points nowhere. Shared files are reached
relative to the repository (``../shared``, see ``tests/paper.py``); temporary files through
``tmp_path`` or :mod:`tempfile`.
"""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# an absolute path whose first component is a machine's work, home or temporary folder; the look-behind
# keeps relative paths (``tests/tmp/...``, ``./tmp/``) and URLs' path parts out
MACHINE_PATH = re.compile(
    r"(?<![\w.~/-])/(?:work|root|scratch|tmp|var/tmp|home/[A-Za-z_][\w.-]*|Users/[A-Za-z_][\w.-]*)/"
    r"|\b[A-Za-z]:\\\\?(?:Users|Documents and Settings)\\\\?"
)


def _tracked_files() -> list[Path]:
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout (no git or no .git): cannot list the tracked files")
    done = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True)
    return [REPO / name for name in done.stdout.decode("utf-8").split("\0") if name]


def find_machine_paths(text: str) -> list[str]:
    return [m.group(0) for m in MACHINE_PATH.finditer(text)]


@pytest.mark.parametrize(("text", "found"), [
    ("see " + "/wo" + "rk/shared/design/notes.md", True),
    ("open('" + "/ro" + "ot/data.csv')", True),
    ("cd " + "/ho" + "me/alice/thunnus", True),
    ("written to " + "/t" + "mp/run/out.csv", True),
    (r"C:" + "\\" + r"Users\bob\thunnus", True),
    ("../shared/reference/paper_results.json", False),
    ("tests/tmp/x.py and src/thunnus/data/tmp/", False),
    ("https://example.org/home/page/", False),
    ("a ratio 1/tmp/2 in prose", False),
])
def test_the_pattern_finds_machine_paths_and_only_those(text, found):
    assert bool(find_machine_paths(text)) is found


def test_no_tracked_file_names_a_machine_path():
    offenders = []
    for path in _tracked_files():
        if not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue                                   # binary (images): no paths to read
        for lineno, line in enumerate(text.splitlines(), start=1):
            for hit in find_machine_paths(line):
                offenders.append(f"{path.relative_to(REPO)}:{lineno}: {hit}")
    assert not offenders, "absolute machine paths in tracked files:\n" + "\n".join(offenders)
