"""The tutorial in python/README.md runs as written, against a real `uamp serve` on the port it
names (7700 is replaced by a free one), from the repository root."""

import os
import pathlib
import re

import pytest

from test_client import SOURCE, server  # noqa: F401  (the server fixture)


def test_the_tutorial_runs_as_written(server, tmp_path, monkeypatch):  # noqa: F811
    text = (SOURCE / "python" / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 4, "the tutorial has four code blocks"
    code = "\n".join(blocks).replace("127.0.0.1:7700", server)
    monkeypatch.chdir(SOURCE)
    out = tmp_path / "tracking.png"
    code = code.replace('fig.savefig("tracking.png")', f'fig.savefig({str(out)!r})')
    namespace = {}
    exec(compile(code, "python/README.md", "exec"), namespace)  # noqa: S102
    assert out.stat().st_size > 10000, "the plot was written"
    assert namespace["plan"].succeeded and namespace["sim"].succeeded
    served, local = namespace["served"].to_dict(), namespace["plan"].to_dict()
    assert [s["trajectory"] for s in served["steps"]] == [s["trajectory"] for s in local["steps"]]
