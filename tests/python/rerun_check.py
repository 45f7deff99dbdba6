"""What Rerun's own MCAP importer makes of a recording, as JSON.

Usage: rerun_check.py FILE.mcap
       rerun_check.py --rrd FILE.rrd
       rerun_check.py --blueprint FILE.rbl

Reads FILE.mcap with rerun.chunk.McapReader (the importer behind `rerun
FILE.mcap` and `rerun mcap convert`), on duration timelines as `rerun mcap
convert --timeline-type duration` does, and prints for each entity: the
archetypes its data columns belong to, its row count, the Arrow type of its
`message_log_time` timeline, and the values of its first and last rows for
`Scalars:scalars` and `Points3D:positions`.

With --rrd, the same findings for a recording `rerun mcap convert` wrote.
With --blueprint, reads a blueprint file with rerun.chunk.RrdReader and
prints its application ids, its views' origins and their content queries.
"""

import json
import sys

import rerun.chunk as rc


def blueprint(path: str) -> None:
    reader = rc.RrdReader(path)
    out: dict = {"origins": [], "contents": [], "stores": len(reader.blueprints())}
    for store in reader.blueprints():
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            for name, key in [
                ("ViewBlueprint:space_origin", "origins"),
                ("ViewContents:query", "contents"),
            ]:
                if name in batch.schema.names:
                    out[key] += [str(v) for v in batch.column(name).to_pylist()]
    json.dump(out, sys.stdout, indent=1)


def main() -> None:
    if sys.argv[1] == "--blueprint":
        blueprint(sys.argv[2])
        return
    if sys.argv[1] == "--rrd":
        chunks = rc.RrdReader(sys.argv[2]).stream()
    else:
        chunks = rc.McapReader(sys.argv[1], timeline_type="duration_ns").stream()
    entities: dict = {}
    for chunk in chunks:
        batch = chunk.to_record_batch()
        entity = entities.setdefault(
            chunk.entity_path,
            {"archetypes": set(), "rows": 0, "log_time": None, "first": {}, "last": {}},
        )
        data = False
        for field in batch.schema:
            meta = {k.decode(): v.decode() for k, v in (field.metadata or {}).items()}
            if meta.get("rerun:kind") == "index" and field.name == "message_log_time":
                entity["log_time"] = str(field.type)
            if meta.get("rerun:kind") != "data":
                continue
            archetype = meta.get("rerun:archetype", "")
            if archetype.startswith("rerun.archetypes.Mcap"):
                continue  # the channel's and schema's description
            data = True
            entity["archetypes"].add(archetype or field.name)
            if field.name in ("Scalars:scalars", "Points3D:positions"):
                values = batch.column(field.name).to_pylist()
                entity["first"].setdefault(field.name, values[0])
                entity["last"][field.name] = values[-1]
        if data:
            entity["rows"] += batch.num_rows
    for entity in entities.values():
        entity["archetypes"] = sorted(entity["archetypes"])
    json.dump(entities, sys.stdout, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
