#!/usr/bin/env python3
"""The cohort summary of the bullseye workflow (workflow/Snakefile, rule cohort).

Reads each case's merged experiment (runs.csv, summary.csv) and plan (results.json)
and writes into --out:
  runs.csv      every case's runs.csv rows, targets named CASE/TARGET (one grid)
  summary.csv   per case and variant the experiment's own numbers, and per variant
                the cohort's: mean and sd over all targets of the per-target mean best R
  summary.md    the same as tables (research use only)
  index.html    a self-contained page linking every patient's report, with each
                target's R; every string from the inputs is escaped
Standard library only. Exits 2 with a one-line message naming the file on bad input.
"""
import argparse
import csv
import html
import io
import json
import os
import statistics
import sys


class InputProblem(Exception):
    pass


def read_csv(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise InputProblem(f"{path}: cannot read ({e.strerror})")
    except (csv.Error, UnicodeDecodeError) as e:
        raise InputProblem(f"{path}: not a readable CSV file ({e})")
    if not rows:
        raise InputProblem(f"{path}: empty")
    return rows


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise InputProblem(f"{path}: cannot read ({e.strerror})")
    except json.JSONDecodeError as e:
        raise InputProblem(f"{path}: not JSON ({e.msg} at line {e.lineno})")
    except (ValueError, RecursionError) as e:  # bad UTF-8, huge numbers, deep nesting
        raise InputProblem(f"{path}: not readable JSON ({type(e).__name__})")


def write_atomically(path, text):
    partial = path + ".partial"
    with open(partial, "w", newline="") as f:
        f.write(text)
    os.replace(partial, path)


def fixed(x, digits=2):
    return f"{x:.{digits}f}"


def number(text, where):
    """A finite float from a CSV cell or a JSON value, or InputProblem naming `where`."""
    if isinstance(text, bool):
        raise InputProblem(f"{where}: not a number ({text!r})")
    try:
        value = float(text)
    except (TypeError, ValueError, OverflowError):
        raise InputProblem(f"{where}: not a number ({str(text)[:40]!r})")
    # Distances, radii and times of a plan: anything beyond this is damage.
    if not abs(value) <= 1e9:
        raise InputProblem(f"{where}: not a plausible finite number ({str(text)[:40]!r})")
    return value


def check_summary(rows, path):
    """A case's summary.csv: the experiment's header, every row as long, R a number."""
    header = rows[0]
    if len(header) < 6 or header[0] != "variant" or header[3] != "mean_best_r_mm":
        raise InputProblem(f"{path}: header {','.join(header)}: not an experiment's summary.csv")
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputProblem(f"{path}: line {i}: {len(row)} fields, the header has {len(header)}")
        number(row[3], f"{path}: line {i}: mean_best_r_mm")
    if len(rows) < 2:
        raise InputProblem(f"{path}: no variant rows")


def plan_targets(results, path):
    """The targets of a plan's results.json, each checked for what the index shows."""
    if not isinstance(results, dict):
        raise InputProblem(f"{path}: not a JSON object")
    targets = results.get("targets")
    if not isinstance(targets, list):
        raise InputProblem(f"{path}: targets: missing or not a list")
    for i, t in enumerate(targets):
        where = f"{path}: targets[{i}]"
        if not isinstance(t, dict):
            raise InputProblem(f"{where}: not an object")
        number(t.get("best_radius_mm", 0.0), f"{where}.best_radius_mm")
        ras = t.get("target_ras", [])
        if not isinstance(ras, list) or len(ras) not in (0, 3):
            raise InputProblem(f"{where}.target_ras: not [R, A, S]")
        for v in ras:
            number(v, f"{where}.target_ras")
    return targets


def per_target_finals(runs_rows, path):
    """variant -> target -> [best R at the end of each run] from a runs.csv."""
    header, body = runs_rows[0], runs_rows[1:]
    if len(header) != 5 or header[0] != "variant" or header[4] != "best_r_mm":
        raise InputProblem(f"{path}: header {','.join(header)}: not an experiment's runs.csv")
    last = {}
    for i, row in enumerate(body, start=2):
        if len(row) != 5:
            raise InputProblem(f"{path}: line {i}: expected 5 fields")
        grid = number(row[3], f"{path}: line {i}: {header[3]}")
        value = number(row[4], f"{path}: line {i}: best_r_mm")
        key = (row[0], row[1], row[2])
        if key not in last or grid >= last[key][0]:
            last[key] = (grid, value)
    finals = {}
    for (variant, target, _run), (_grid, value) in last.items():
        finals.setdefault(variant, {}).setdefault(target, []).append(value)
    return finals


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--cases", nargs="+", required=True)
    parser.add_argument("--plans", nargs="+", required=True)
    parser.add_argument("--experiments", nargs="+", required=True)
    args = parser.parse_args()
    if not len(args.cases) == len(args.plans) == len(args.experiments):
        raise InputProblem("--cases, --plans and --experiments must name as many folders each")

    runs_out = io.StringIO()
    runs_writer = csv.writer(runs_out, lineterminator="\n")
    grid_header = None
    cohort_finals = {}   # variant -> "case/target" -> finals
    case_summaries = []  # (case, header, rows)
    variants = []
    for case, experiment in zip(args.cases, args.experiments):
        runs_path = os.path.join(experiment, "runs.csv")
        rows = read_csv(runs_path)
        finals_by_variant = per_target_finals(rows, runs_path)  # checks every row first
        if not finals_by_variant:
            raise InputProblem(f"{runs_path}: no runs")
        if grid_header is None:
            grid_header = rows[0]
            runs_writer.writerow(grid_header)
        elif rows[0] != grid_header:
            raise InputProblem(f"{runs_path}: header {','.join(rows[0])} differs from the first "
                               f"case's {','.join(grid_header)} (one grid for the cohort)")
        for row in rows[1:]:
            runs_writer.writerow([row[0], f"{case}/{row[1]}"] + row[2:])
        for variant, targets in finals_by_variant.items():
            if variant not in variants:
                variants.append(variant)
            for target, finals in targets.items():
                cohort_finals.setdefault(variant, {})[f"{case}/{target}"] = finals
        summary_path = os.path.join(experiment, "summary.csv")
        summary = read_csv(summary_path)
        check_summary(summary, summary_path)
        case_summaries.append((case, summary[0], summary[1:]))

    summary_out = io.StringIO()
    summary_writer = csv.writer(summary_out, lineterminator="\n")
    summary_writer.writerow(["case"] + case_summaries[0][1])
    for case, header, rows in case_summaries:
        if header != case_summaries[0][1]:
            raise InputProblem(f"{case}: summary.csv columns differ from the first case's")
        for row in rows:
            summary_writer.writerow([case] + row)
    cohort_rows = []
    for variant in variants:
        per_target = [statistics.mean(v) for v in cohort_finals[variant].values()]
        mean_r = statistics.mean(per_target)
        sd_r = statistics.stdev(per_target) if len(per_target) > 1 else 0.0
        runs = max(len(v) for v in cohort_finals[variant].values())
        cohort_rows.append((variant, len(per_target), runs, mean_r, sd_r))
        summary_writer.writerow(["cohort", variant, len(per_target), runs, fixed(mean_r, 4),
                                 fixed(sd_r, 4)] + [""] * (len(case_summaries[0][1]) - 5))

    md = [f"# Cohort: {len(args.cases)} cases", "",
          "Research use only. Mean over targets of the per-target mean best R at the budget "
          "(mm), per case and over the whole cohort; each case's own table is in its "
          "experiment's summary.md.", ""]
    md.append("| variant | " + " | ".join(args.cases) + " | cohort (targets x runs) | sd over targets |")
    md.append("|---|" + "---|" * (len(args.cases) + 2))
    for variant, targets, runs, mean_r, sd_r in cohort_rows:
        cells = []
        for case, header, rows in case_summaries:
            row = next((r for r in rows if r[0] == variant), None)
            cells.append(fixed(float(row[3])) if row else "-")
        md.append(f"| {variant} | " + " | ".join(cells) +
                  f" | {fixed(mean_r)} ({targets} x {runs}) | {fixed(sd_r)} |")
    md.append("")

    esc = html.escape
    page = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
            "<title>bullseye cohort</title>",
            "<style>body{font-family:sans-serif;margin:2em;max-width:60em}"
            "table{border-collapse:collapse;margin:0.5em 0 1.5em}"
            "td,th{border:1px solid #999;padding:0.2em 0.6em;text-align:left}"
            ".ruo{background:#fee;border:1px solid #c00;padding:0.5em}</style></head><body>",
            f"<h1>bullseye cohort: {len(args.cases)} cases</h1>",
            '<p class="ruo"><strong>Research use only.</strong> Not for clinical use. '
            "Coordinates are RAS, mm.</p>",
            "<h2>The evaluation over the cohort</h2>", "<table><tr><th>variant</th>"
            "<th>targets x runs</th><th>mean best R (mm)</th><th>sd over targets (mm)</th></tr>"]
    for variant, targets, runs, mean_r, sd_r in cohort_rows:
        page.append(f"<tr><td>{esc(variant)}</td><td>{targets} x {runs}</td>"
                    f"<td>{fixed(mean_r)}</td><td>{fixed(sd_r)}</td></tr>")
    page.append("</table>")
    page.append("<h2>Patients</h2>")
    for case, plan in zip(args.cases, args.plans):
        results_path = os.path.join(plan, "results.json")
        results = read_json(results_path)
        targets = plan_targets(results, results_path)
        tolerance = number(results.get("placement_tolerance_mm", 2.7),
                           f"{results_path}: placement_tolerance_mm")
        report = os.path.relpath(os.path.join(plan, "report.html"), args.out)
        page.append(f'<h3><a href="{esc(report, quote=True)}">{esc(str(results.get("case_id", case)))}</a>'
                    "</h3><table><tr><th>target</th><th>status</th><th>R (mm)</th>"
                    f"<th>R &gt;= {fixed(tolerance, 1)} mm</th><th>target (RAS, mm)</th></tr>")
        for t in targets:
            ras = t.get("target_ras") or []
            ras_text = ", ".join(f"{float(v):.1f}" for v in ras)
            reaches = "yes" if t.get("reaches_placement_tolerance") else "no"
            page.append(f"<tr><td>{esc(str(t.get('name', '')))}</td>"
                        f"<td>{esc(str(t.get('status', '')))}</td>"
                        f"<td>{fixed(float(t.get('best_radius_mm', 0.0)))}</td>"
                        f"<td>{reaches}</td><td>{esc(ras_text)}</td></tr>")
        page.append("</table>")
    page.append("</body></html>")

    os.makedirs(args.out, exist_ok=True)  # only once every input has been read
    write_atomically(os.path.join(args.out, "runs.csv"), runs_out.getvalue())
    write_atomically(os.path.join(args.out, "summary.csv"), summary_out.getvalue())
    write_atomically(os.path.join(args.out, "summary.md"), "\n".join(md))
    write_atomically(os.path.join(args.out, "index.html"), "\n".join(page) + "\n")
    print(f"cohort: {len(args.cases)} cases, {len(variants)} variants -> {args.out}")


if __name__ == "__main__":
    try:
        main()
    except InputProblem as e:
        print(f"cohort_summary: {e}", file=sys.stderr)
        sys.exit(2)
    except OSError as e:  # the output folder
        print(f"cohort_summary: {e.filename or '--out'}: cannot write ({e.strerror})", file=sys.stderr)
        sys.exit(1)
