"""The README's Python example runs and prints what its comment says."""

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_examples_print_their_comments():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README.md has no python example"
    for code in blocks:
        expected = [
            m.group(1).strip() for m in re.finditer(r"^print\(.*\)\s+#\s*(.*)$", code, re.M)
        ]
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, str(README), "exec"), {})
        printed = [line.strip() for line in out.getvalue().splitlines()]
        assert printed == expected


def test_readme_command_lines_parse():
    """Every `uvms ...` line of the README's text blocks is a valid command line."""
    import shlex

    from uvms.cli import build_parser

    blocks = re.findall(r"```text\n(.*?)```", README.read_text(), flags=re.S)
    lines = "\n".join(blocks).replace("\\\n", " ").splitlines()
    commands = [shlex.split(line, comments=True) for line in lines if line.startswith("uvms ")]
    assert len(commands) >= 10
    for argv in commands:
        args = build_parser().parse_args(argv[1:])
        assert callable(args.func), argv
