"""DuckDB's reading of itersteer's runs.parquet, for tests/it/runs_table.rs.

Reads the SQL query from argv[1] and prints its rows as JSON objects, one
list. Values DuckDB cannot put in JSON (NaN, infinities) become strings.
"""
import json
import math
import sys

import duckdb


def plain(value):
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return value


con = duckdb.connect()
result = con.execute(sys.argv[1])
names = [d[0] for d in result.description]
rows = [{n: plain(v) for n, v in zip(names, row)} for row in result.fetchall()]
json.dump(rows, sys.stdout)
