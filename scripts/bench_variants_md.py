#!/usr/bin/env python3
"""Markdown table of a form_pipeline_bench JSON file run with --variant: one row per dataset,
thread count and variant; RTE_1 / RTE_30 and ATE in metres (s = smoothed, c = causal), Hz,
median / p95 ms a scan, the share of late scans, and the ratios to the dataset's first variant.

    scripts/bench_variants_md.py result.json [more.json ...] > table.md
"""
import json
import math
import sys


def fmt(v, digits):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def main(paths):
    rows = []
    for path in paths:
        with open(path) as f:
            rows += json.load(f)["results"]
    print("| dataset | variant | RTE_1 s / c | RTE_30 s / c | ATE s | Hz | median / p95 ms | late | "
          "x RTE_1 s | x RTE_30 s | x ATE s | x Hz |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    first = {}
    for r in rows:
        m = r["metrics"]
        key = (r["dataset"], r["threads"])
        f = first.setdefault(key, m)
        late = m.get("late_fraction")
        print(f"| {r['dataset']} | {r.get('variant', '')} "
              f"| {fmt(m['rte1_smoothed_m'], 4)} / {fmt(m['rte1_causal_m'], 4)} "
              f"| {fmt(m['rte30_smoothed_m'], 4)} / {fmt(m['rte30_causal_m'], 4)} "
              f"| {fmt(m['ate_smoothed_m'], 4)} | {fmt(m['hz'], 1)} "
              f"| {fmt(m['ms_median'], 0)} / {fmt(m['ms_p95'], 0)} "
              f"| {'-' if late is None else f'{100 * late:.0f} %'} "
              f"| {fmt(ratio(m['rte1_smoothed_m'], f['rte1_smoothed_m']), 2)} "
              f"| {fmt(ratio(m['rte30_smoothed_m'], f['rte30_smoothed_m']), 2)} "
              f"| {fmt(ratio(m['ate_smoothed_m'], f['ate_smoothed_m']), 2)} "
              f"| {fmt(ratio(m['hz'], f['hz']), 2)} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
