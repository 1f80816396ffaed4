"""The one ``main`` of the docs/gen_*.py scripts: write each generated file whose text
differs from what is committed, or with ``--check`` only name them (exit 1)."""
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def committed(path):
    """The file's text, or None when it does not exist yet."""
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except FileNotFoundError:
        return None


def main(targets, argv=None):
    """``targets()`` -> {path: generated text}; the exit status."""
    argv = sys.argv[1:] if argv is None else argv
    check = argv == ["--check"]
    stale = [(path, text) for path, text in targets().items() if committed(path) != text]
    for path, text in stale:
        if not check:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        print("%s %s" % ("stale:" if check else "updated:", os.path.relpath(path, REPO)))
    return 1 if check and stale else 0
