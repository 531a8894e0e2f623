#!/usr/bin/env python3
"""table.py: the markdown table of bench_llvmpipe's JSON lines (run_table.sh's records).

One row per scene, our setting, size and thread count; for each Mesa version found in
the records (newest first) the columns ours ms, llvmpipe ms and their ratio from the
same run, so that every ratio compares two renderers measured in turns in one process.
The times are the records' medians (of the fastest turn when the run took turns); a
configuration measured twice keeps its last record. Usage: table.py RECORDS.jsonl
(prints the table on stdout).
"""
import json
import sys


def mesa_key(version):
    """'25.0.7-2~bpo12+1' -> (25, 0, 7): sorts versions numerically."""
    parts = []
    for p in version.split("-")[0].split("."):
        parts.append(int(p) if p.isdigit() else 0)
    return tuple(parts)


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: table.py RECORDS.jsonl")
    rows, versions, meta = {}, {}, {}
    try:
        with open(argv[1], encoding="utf-8") as f:
            lines = [line for line in f if line.strip()]
    except OSError as e:
        sys.exit(f"table.py: cannot read '{argv[1]}': {e.strerror}")
    for n, line in enumerate(lines, 1):
        try:
            r = json.loads(line)
            key = (r["scene"], r["ours_setting"], r["width"], r["height"], r["threads"])
            mesa = r.get("mesa_version") or r.get("gl_version") or "unknown"  # older records have neither
            cell = (r["ours_ms_median"], r["llvmpipe_ms_median"], r["frac_within_4"])
        except (ValueError, KeyError, TypeError) as e:
            sys.exit(f"table.py: {argv[1]} line {n} is not a bench_llvmpipe record ({e})")
        rows.setdefault(key, {})[mesa] = cell
        versions[mesa] = r["gl_renderer"]
        meta.setdefault("dates", []).append(r.get("date", ""))
        meta.setdefault("commits", set()).add(r.get("commit", "?"))
        meta.setdefault("cpus", {})[key[4]] = r.get("cpus", "?")
        if r.get("timing") == "turns":
            meta["timing"] = f"renderers taking turns by runs ({r.get('turns', '?')} turns of {r.get('warmup', '?')} " \
                             f"warm-up + {r.get('frames', '?')} timed frames, each renderer's fastest turn)"
        else:
            meta["timing"] = f"renderers taking turns frame by frame ({r.get('warmup', '?')} warm-up + " \
                             f"{r.get('frames', '?')} timed frames)"
    if not rows:
        sys.exit(f"table.py: '{argv[1]}' holds no records")
    order = sorted(versions, key=mesa_key, reverse=True)
    dates = sorted(d for d in meta["dates"] if d)
    print(f"bench_llvmpipe records `{argv[1]}`: {dates[0] if dates else '?'} to {dates[-1] if dates else '?'}, "
          f"commit {', '.join(sorted(meta['commits']))}, {meta['timing']}; "
          + "; ".join(f"Mesa {v}: {versions[v]}" for v in order) + ".")
    print()
    head = ["scene", "size", "threads (cpus)"]
    for v in order:
        short = v.split("-")[0]
        head += [f"ours ms (vs {short})", f"llvmpipe {short} ms", "ratio", "within 4/255"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    scene_order = {"toon": 0, "bump": 1, "env": 2}
    for key in sorted(rows, key=lambda k: (scene_order.get(k[0], 9), k[0], k[1] != "seed", k[1], k[2] * k[3], k[4])):
        scene, setting, w, h, threads = key
        name = scene if setting == "seed" else f"{scene} `{setting}`"
        out = [name, f"{w}x{h}", f"{threads} ({meta['cpus'][threads]})"]
        for v in order:
            c = rows[key].get(v)
            out += [f"{c[0]:.2f}", f"{c[1]:.2f}", f"{c[1] / c[0]:.2f}", f"{c[2]:.4f}"] if c else ["", "", "", ""]
        print("| " + " | ".join(out) + " |")


if __name__ == "__main__":
    main(sys.argv)
