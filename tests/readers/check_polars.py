"""Cross-check of trim-mcap's polars loader: reads the branch channels of an MCAP file with the
Python `mcap` package (CRCs validated), decodes them into a Python polars frame with the same
column rule as the Rust loader (README, "analyze"), and compares with the trims.parquet that
`trim-mcap analyze --out` wrote. Exit 1 on any difference."""
import json
import sys

import polars as pl
from mcap.reader import make_reader


def columns(schema: dict, prefix: str = "", path: tuple = ()):
    """(name, path, dtype) in schema order: nested objects joined with '.', fixed-length
    numeric arrays split into name_0, name_1, ...; other arrays as JSON text."""
    out = []
    for key, sub in schema.get("properties", {}).items():
        name = f"{prefix}.{key}" if prefix else key
        p = path + (key,)
        t = sub.get("type")
        if t == "object":
            out += columns(sub, name, p)
        elif t == "array":
            item = sub.get("items", {}).get("type")
            lo, hi = sub.get("minItems"), sub.get("maxItems")
            if item in ("number", "integer") and lo is not None and lo == hi and hi <= 64:
                dt = pl.Float64 if item == "number" else pl.Int64
                out += [(f"{name}_{i}", p + (i,), dt) for i in range(hi)]
            else:
                out.append((name, p, "json"))
        else:
            out.append((name, p, {"number": pl.Float64, "integer": pl.Int64, "boolean": pl.Boolean, "string": pl.String}.get(t, "json")))
    return out


def get(doc, path):
    for k in path:
        try:
            doc = doc[k]
        except (KeyError, IndexError, TypeError):
            return None
    return doc


def main(mcap_path: str, parquet_path: str) -> int:
    rows: dict[str, list] = {}
    specs = None
    with open(mcap_path, "rb") as f:
        for schema, channel, message in make_reader(f, validate_crcs=True).iter_messages(log_time_order=False):
            if "/branch_" not in channel.topic:
                continue
            if specs is None:
                specs = columns(json.loads(schema.data))
                rows = {"topic": [], "log_time": [], "sequence": [], **{n: [] for n, _, _ in specs}}
            doc = json.loads(message.data)
            rows["topic"].append(channel.topic)
            rows["log_time"].append(message.log_time)
            rows["sequence"].append(message.sequence)
            for name, path, dt in specs:
                v = get(doc, path)
                if dt == "json":
                    v = None if v is None else json.dumps(v, separators=(",", ":"))
                elif dt == pl.Float64 and v is not None:
                    v = float(v)
                rows[name].append(v)
    if specs is None:
        print("no branch channels", file=sys.stderr)
        return 1
    schema = {"topic": pl.String, "log_time": pl.Int64, "sequence": pl.Int64}
    schema.update({n: (pl.String if dt == "json" else dt) for n, _, dt in specs})
    ours = pl.DataFrame(rows, schema=schema).sort(["topic", "log_time"])
    theirs = pl.read_parquet(parquet_path).select(list(schema)).sort(["topic", "log_time"])
    if ours.shape != theirs.shape:
        print(f"shape {theirs.shape} in parquet, {ours.shape} from the MCAP", file=sys.stderr)
        return 1
    for name in schema:
        a, b = ours[name], theirs[name]
        if a.dtype != b.dtype or not a.equals(b):
            bad = (a != b).arg_true()[:3].to_list() if a.dtype == b.dtype else []
            print(f"column {name} differs ({a.dtype} vs {b.dtype}) at rows {bad}", file=sys.stderr)
            return 1
    json.dump({"rows": ours.height, "columns": len(schema)}, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
