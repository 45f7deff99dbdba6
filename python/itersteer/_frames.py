"""The runs table of a sweep as a DataFrame: each function imports only its
own library. Columns come as ``(name, kind, values)`` with ``kind`` one of
``text``, ``integer``, ``real``, ``flag``, and ``None`` for a null, in the
order and with the names of ``runs.parquet``."""


def to_arrow(columns):
    import pyarrow as pa

    types = {"text": pa.string(), "integer": pa.int64(), "real": pa.float64(), "flag": pa.bool_()}
    return pa.table({name: pa.array(values, type=types[kind]) for name, kind, values in columns})


def to_polars(columns):
    import polars as pl

    types = {"text": pl.Utf8, "integer": pl.Int64, "real": pl.Float64, "flag": pl.Boolean}
    return pl.DataFrame([pl.Series(name, values, dtype=types[kind]) for name, kind, values in columns])


def to_pandas(columns):
    import pandas as pd

    # pandas' nullable types keep a null apart from a value: an integer
    # column with a null stays integer, a missing margin stays missing.
    types = {"text": "string", "integer": "Int64", "real": "Float64", "flag": "boolean"}
    return pd.DataFrame({name: pd.array(values, dtype=types[kind]) for name, kind, values in columns})
