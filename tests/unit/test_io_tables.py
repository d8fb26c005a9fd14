"""A damaged result table is one error naming the file, whatever the reader's own error."""

from __future__ import annotations

import pandas as pd
import pytest

from dualspin.errors import DualspinError
from dualspin.io import read_table, write_table


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_truncated_table_is_one_error_naming_it(tmp_path, suffix):
    path = tmp_path / f"t{suffix}"
    write_table(pd.DataFrame({"a": range(1000), "b": [0.5] * 1000}), path)
    assert len(read_table(path)) == 1000
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2] if suffix == ".parquet" else b"\x00\xff" * 10)
    with pytest.raises(DualspinError) as info:
        read_table(path)
    text = str(info.value)
    assert text.startswith(f"{path}: not a readable ") and "\n" not in text
    assert text.endswith("the file is damaged or incomplete; delete it and rerun")


def test_missing_table_names_it(tmp_path):
    with pytest.raises(DualspinError, match="x.parquet: no such file$"):
        read_table(tmp_path / "x.parquet")
