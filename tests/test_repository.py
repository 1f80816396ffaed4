"""The repository is self-contained: no file git tracks points at documents outside it
(the project's notes live in docs/; a clone has nothing beside it). Integration tier: it
runs git. Skipped, saying why, outside a git checkout or without git."""
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parent.parent

# regular expressions for `git grep -E`; written so that this file does not match them
OUTSIDE = [r"\.\./shared\b", "/work" + "/shared"]


@pytest.fixture(scope="module")
def checkout():
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    inside = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--is-inside-work-tree"],
                            capture_output=True, text=True, check=False)
    if inside.returncode != 0 or inside.stdout.strip() != "true":
        pytest.skip("not a git checkout: %s" % (inside.stderr.strip() or inside.stdout.strip()))
    return str(REPO)


@pytest.mark.parametrize("pattern", OUTSIDE)
def test_no_tracked_file_refers_to_documents_outside_the_repository(checkout, pattern):
    found = subprocess.run(["git", "-C", checkout, "grep", "-n", "-E", pattern],
                           capture_output=True, text=True, check=False)
    assert found.returncode == 1, found.stdout or found.stderr   # 1: no match, >1: an error
