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


def test_directory_is_not_read_as_a_table(tmp_path):
    (tmp_path / "t.parquet").mkdir()
    with pytest.raises(DualspinError, match="t.parquet: not a readable Parquet table"):
        read_table(tmp_path / "t.parquet")


def test_parquet_goes_through_arrows_own_files(tmp_path, monkeypatch):
    """No Python file object is handed to Arrow: its I/O threads would call back into Python
    and, still doing so at interpreter exit, abort the finished process."""
    import pandas.io.common

    def python_file(*args, **kwargs):
        raise AssertionError("a Python file object was opened for Arrow")

    monkeypatch.setattr(pandas.io.common, "get_handle", python_file)
    monkeypatch.setattr("pandas.io.parquet.get_handle", python_file)
    path = tmp_path / "t.parquet"
    table = pd.DataFrame({"k2": [0.25, 0.5], "variant": ["derived", "improved"]})
    write_table(table, path)
    pd.testing.assert_frame_equal(read_table(path), table)
