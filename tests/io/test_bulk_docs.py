"""The example of docs/bulk_data.md runs as it stands and prints what the page says."""

import re
import warnings
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "bulk_data.md"

pytestmark = pytest.mark.optional("pynastran")


def example() -> str:
    text = DOC.read_text()
    start = text.index("## Example")
    blocks = re.findall(r"```python\n(.*?)```", text[start:text.index("\n## ", start + 5)],
                        re.S)
    assert len(blocks) == 1
    return blocks[0]


def test_the_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an example that warns is a bad example
        exec(compile(example(), str(DOC), "exec"), {})  # noqa: S102 - our own docs
    out = capsys.readouterr().out
    deflection, beam = map(float, re.search(r"tip deflection ([\d.]+) mm, beam theory "
                                            r"([\d.]+) mm", out).groups())
    assert 0.95 < deflection / beam < 1.0  # the plate is stiffer than the beam
    assert "PLOAD4 resultant 1.0000 N = p A = 1.0000 N" in out
    # the page quotes the printed lines
    text = DOC.read_text()
    line = re.search(r"tip deflection [\d.]+ mm, beam theory [\d.]+ mm", out).group()
    assert f"`{line}`" in text
    freqs = re.search(r"frequencies \[Hz\]: \[(.*)\]", out).group(1).split()
    assert f"the frequencies {', '.join(freqs)} Hz" in text
