"""Regenerate the generated blocks of the README and the docs from their sources of truth.

A block is delimited by ``<!-- BEGIN:name -->`` / ``<!-- END:name -->`` and lives in exactly
one file (:data:`TARGETS`):

* ``README.md`` ``mission-list``: the mission names of ``config/missions``, per scenario;
* ``docs/missions.md`` ``missions``: one row per mission (scenario, robots, description);
* ``docs/parameters.md`` ``parameters``: the parameter sections of the package READMEs
  (``src/*/README.md``, every ``## Parameters...`` section);
* ``docs/bench.md`` ``bench``: ``results/bench.json`` with the unit of every figure;
* ``docs/agreement.md`` ``agreement``: the compared families and tolerances of
  ``plume_bringup/agreement.py`` and ``results/agreement.csv`` when it exists;
* ``results/README.md`` ``results``: the committed result tables (``results/*.csv``).

``python tools/update_readme.py`` rewrites the files; ``--check`` rewrites nothing and exits 1
if any block is stale, or a file or a block's markers are missing.
"""

from __future__ import annotations

import ast
import csv
import json
import os
import pathlib
import re
import sys
import textwrap
from typing import Callable, Dict, List, Tuple

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: result table -> (title, command that writes it)
RESULT_TABLES = [
    ('results/tracer_table18_1.csv', 'Table 18.1 reproduced (headless, wind tunnel)',
     'make results-tracer'),
    ('results/tracer_table20_1.csv', 'Table 20.1 reproduced (headless, Webots 3D)',
     'make results-tracer'),
    ('results/tracer_table20_1_paired.csv',
     'Table 20.1, paired on the seed: final error 3D minus 2D (95 % t interval)',
     'make results-tracer'),
    ('results/tracer_3d_full.csv',
     'Full-3D tracing, five flyers against the single flyer (beyond the thesis, webots_3d)',
     'python -m plume_bringup.experiments tracer_3d_full'),
    ('results/robot_loss.csv',
     'Robot loss: a robot silenced during tracing (beyond the thesis, real-trial tunnel)',
     'python -m plume_bringup.experiments robot_loss'),
    ('results/follower.csv', 'Range-based follower (headless, Part III and V)',
     'make results-follower'),
    ('results/eval_summary.csv', 'Method comparison (make eval)', 'make eval'),
    ('results/eval_quick_summary.csv', 'Method comparison, quick version (make eval-quick)',
     'make eval-quick'),
    ('results/missions.csv', 'Every mission through the launcher in the ROS graph',
     'make missions'),
]
#: columns left out of the generated tables (machine-local paths)
DROPPED_COLUMNS = {'bag'}

#: bench figure (regular expression on its key) -> (unit, meaning); every key needs one
BENCH_UNITS: List[Tuple[str, str, str]] = [
    (r'conc_queries_per_s_(\d+)filaments', 'queries/s (wall)',
     'concentration point queries against {0} filaments'),
    (r'conc_calls_per_s_5points_(\d+)filaments', 'calls/s (wall)',
     'concentration calls for five points (one team) against {0} filaments'),
    (r'controller_step_us_(mean|p95)', 'µs', 'one TracerCore.step call ({0})'),
    (r'mission_graph_rtf', 'sim s / wall s',
     'default mission in the ROS graph (launcher, world, 5 robot hosts, recorder), lockstep'),
    (r'mission_graph_sim_s', 's (sim)', 'sim time of that graph run'),
    (r'mission_graph_rtf_(with|without)_bridge', 'sim s / wall s',
     'default mission (60 s) in the graph {0} the Foxglove bridge (with: one client '
     'subscribed to everything)'),
    (r'bridge_rtf_ratio', 'ratio', 'graph RTF with the bridge and a client / without'),
    (r'bridge_client_messages', 'messages', 'what that client received'),
    (r'bridge_client_mb', 'MB', 'the bytes of those messages'),
    (r'mission_headless_rtf', 'sim s / wall s',
     '5-robot wind-tunnel mission in the headless runner (no DDS)'),
    (r'mission_headless_rtf_per_cpu_s', 'sim s / CPU s',
     'the same mission, per CPU second of the process'),
    (r'world_headless_filaments', 'filaments', 'plume size of the headless world benchmark'),
    (r'world_headless_rtf_per_cpu_s', 'sim s / CPU s',
     '5-robot wind-tunnel world alone, per CPU second of the process'),
    (r'world_headless_rtf', 'sim s / wall s', '5-robot wind-tunnel world alone, no DDS'),
    (r'world_headless_steps_per_s', 'steps/s (wall)', 'world steps of that benchmark'),
    (r'world_node_rtf1_achieved_5robots', 'sim s / wall s',
     'world node with 5 Kheperas asked for real time (1.0 = kept up)'),
    (r'world_node_rtf_5robots', 'sim s / wall s',
     'world node with 5 Kheperas as fast as possible, every topic published'),
    (r'sweep_runs_per_min_(\d)_workers?', 'runs/min (wall)',
     'benchmark sweep (12 Table 18.1 runs) on a local Dask cluster of {0} worker(s)'),
    (r'sweep_runs_per_min_scheduler_2_workers', 'runs/min (wall)',
     'the same through a loopback `dask scheduler` and two `dask worker` processes'),
    (r'sweep_speedup_2_workers', 'ratio', 'sweep throughput, 2 local workers / 1'),
    (r'standard_sweep_runs', 'runs', 'the full-size standard evaluation (every table)'),
    (r'standard_sweep_worker_min', 'min (one worker)',
     'its estimated cost here, from the committed per-run costs'),
    (r'standard_sweep_wall_min', 'min (wall, 2 workers)', 'its estimated wall time here'),
    (r'world_speedup_vs_reference', 'ratio',
     'world step: the reference (plain numpy) kernel time / the compiled kernel time, one run'),
    (r'world_step_us_(\d+)filaments', 'µs (CPU)', 'one world step with {0} filaments'),
    (r'world_step_us_(fast|reference)', 'µs (CPU)',
     'one 5-robot tunnel world step with the {0} plume kernel (interleaved, one run)'),
    (r'world_step_us_(\d+)robots', 'µs (CPU)', 'one world step with {0} robots'),
    (r'world_to_driver_latency_ms_(p\d+)', 'ms (wall)',
     'world clock reaching a sample time to the odour reading in another process ({0})'),
]


# ------------------------------------------------------------------------------------ missions
def _missions() -> List[Tuple[str, dict]]:
    out = []
    for path in sorted((ROOT / 'config' / 'missions').glob('*.yaml')):
        out.append((path.stem, yaml.safe_load(path.read_text())['mission']))
    return out


def mission_list_block() -> str:
    """Return the mission names grouped by scenario, one wrapped list item per scenario."""
    groups: Dict[str, List[str]] = {}
    for name, mission in _missions():
        groups.setdefault(mission['world']['scenario'], []).append(f'`{name}`')
    lines = []
    for scenario in sorted(groups):
        item = f'- {scenario}: ' + ', '.join(groups[scenario])
        lines += textwrap.wrap(item, width=96, subsequent_indent='  ',
                               break_long_words=False, break_on_hyphens=False)
    return '\n'.join(lines)


def missions_block() -> str:
    """Return the missions table."""
    rows = ['| mission | scenario | robots (platform, role) | what it shows |',
            '|---|---|---|---|']
    for name, mission in _missions():
        robots = ', '.join(f"{r['name']} ({r['platform']}, {r['role']})"
                           for r in mission['robots'])
        rows.append(f"| `{name}` | {mission['world']['scenario']} | {robots} | "
                    f"{mission.get('description', '')} |")
    return '\n'.join(rows)


# ---------------------------------------------------------------------------------- parameters
def _relink(text: str, source_dir: pathlib.Path, target_dir: pathlib.Path) -> str:
    """Rewrite the relative markdown links of ``text`` from ``source_dir`` to ``target_dir``."""
    def fix(match):
        link = match.group(2)
        if re.match(r'[a-z]+:|#|/', link):
            return match.group(0)
        path, _, anchor = link.partition('#')
        moved = os.path.relpath(source_dir / path, target_dir)
        return f"{match.group(1)}({moved}{'#' + anchor if anchor else ''})"
    return re.sub(r'(\]\s*)\(([^)\s]+)\)', fix, text)


def parameters_block(target_dir: pathlib.Path = ROOT / 'docs') -> str:
    """Return the parameter sections of the package READMEs, headings demoted."""
    parts = []
    for readme in sorted(ROOT.glob('src/*/README.md')):
        text = readme.read_text()
        for match in re.finditer(r'^## (Parameters[^\n]*)\n(.*?)(?=^## |\Z)', text,
                                 re.S | re.M):
            body = re.sub(r'^### ', '#### ', match.group(2), flags=re.M).strip()
            body = _relink(body, readme.parent, target_dir)
            link = os.path.relpath(readme, target_dir)
            parts.append(f'### {readme.parent.name}: {match.group(1)}\n\n'
                         f'(from [`{readme.relative_to(ROOT)}`]({link}))\n\n{body}')
    return '\n\n'.join(parts)


# ------------------------------------------------------------------------------------- bench
def bench_unit(key: str) -> Tuple[str, str]:
    """Return ``(unit, meaning)`` of a bench figure; ``ValueError`` for an unknown key."""
    for pattern, unit, meaning in BENCH_UNITS:
        match = re.fullmatch(pattern, key)
        if match:
            return unit, meaning.format(*match.groups())
    raise ValueError(f'results/bench.json: no unit known for {key!r}; add it to BENCH_UNITS '
                     f'in tools/update_readme.py')


def bench_block() -> str:
    """Return results/bench.json as a table with units."""
    path = ROOT / 'results' / 'bench.json'
    if not path.exists():
        return '_No benchmark run yet: `make bench`._'
    data = json.loads(path.read_text())
    rows = ['| figure | value | unit | what |', '|---|---|---|---|']
    for key, value in sorted(data.items()):
        unit, meaning = bench_unit(key)
        rows.append(f'| `{key}` | {value} | {unit} | {meaning} |')
    return '\n'.join(rows)


# --------------------------------------------------------------------------------- agreement
def _module_constant(path: pathlib.Path, name: str):
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.AnnAssign):
            target = node.target
        elif isinstance(node, ast.Assign):
            target = node.targets[0]
        else:
            continue
        if isinstance(target, ast.Name) and target.id == name:
            return ast.literal_eval(node.value)
    raise ValueError(f'{path}: no constant {name}')


def agreement_block() -> str:
    """Return the agreement families with their tolerances, and the measured rows if any."""
    module = ROOT / 'src' / 'plume_bringup' / 'plume_bringup' / 'agreement.py'
    families = _module_constant(module, 'FAMILIES')
    tolerances = _module_constant(module, 'TOLERANCES')
    rows = ['| family | mission | overrides (both runs) | accepted \\|graph − headless\\| |',
            '|---|---|---|---|']
    for family in sorted(families):
        mission, overrides = families[family]
        given = ', '.join(f'`{k}={v}`' for k, v in overrides.items()) or '–'
        accepted = ', '.join(f'{k} ≤ {v}' for k, v in tolerances.get(family, {}).items())
        rows.append(f'| {family} | `{mission}` | {given} | {accepted} |')
    text = '\n'.join(rows)
    measured = ROOT / 'results' / 'agreement.csv'
    if measured.exists():
        text += '\n\n' + _csv_table(measured, keep=lambda c: c in {
            'family', 'seed', 'graph_reason', 'headless_reason', 'track_max_difference_m',
            'within_tolerance'} or c.startswith('difference_'))
    else:
        text += ('\n\nNot measured yet (`results/agreement.csv`): '
                 '`tools/with_env.sh python -m plume_bringup.agreement --seeds 0-9 '
                 '--csv results/agreement.csv`.')
    return text


# ----------------------------------------------------------------------------------- results
def _csv_table(path: pathlib.Path, keep: Callable[[str], bool] = lambda c: True) -> str:
    with open(path, newline='') as handle:
        rows = list(csv.reader(handle))
    if not rows:
        return ''
    columns = [i for i, c in enumerate(rows[0]) if c not in DROPPED_COLUMNS and keep(c)]
    lines = ['| ' + ' | '.join(rows[0][i] for i in columns) + ' |',
             '|' + '---|' * len(columns)]
    for row in rows[1:]:
        lines.append('| ' + ' | '.join(_short(row[i]) if i < len(row) else ''
                                       for i in columns) + ' |')
    return '\n'.join(lines)


def results_block() -> str:
    """Return every committed result CSV as a markdown table (or how to make it)."""
    parts = []
    for relative, title, command in RESULT_TABLES:
        path = ROOT / relative
        name = pathlib.Path(relative).name
        if not path.exists():
            parts.append(f'**{title}**: not generated yet (`{name}`, `{command}`).')
            continue
        table = _csv_table(path)
        if table:
            parts.append(f'**{title}** ([`{name}`]({name}), `{command}`)\n\n{table}')
    return '\n\n'.join(parts)


def _short(cell: str) -> str:
    try:
        value = float(cell)
    except ValueError:
        return cell.replace('|', '/')
    if value != value:
        return 'nan'
    if cell.isdigit():
        return cell
    return f'{value:.4g}'


#: file -> block name -> builder
TARGETS: Dict[str, Dict[str, Callable[[], str]]] = {
    'README.md': {'mission-list': mission_list_block},
    'docs/missions.md': {'missions': missions_block},
    'docs/parameters.md': {'parameters': parameters_block},
    'docs/bench.md': {'bench': bench_block},
    'docs/agreement.md': {'agreement': agreement_block},
    'results/README.md': {'results': results_block},
}


def render(text: str, blocks: Dict[str, Callable[[], str]]) -> Tuple[str, List[str]]:
    """Return ``text`` with every block of ``blocks`` replaced, and the blocks not found once."""
    missing = []
    for name, builder in blocks.items():
        pattern = re.compile(rf'(<!-- BEGIN:{re.escape(name)} -->\n)(.*?\n)?'
                             rf'(<!-- END:{re.escape(name)} -->)', re.S)
        if len(pattern.findall(text)) != 1:
            missing.append(name)
            continue
        block = builder()
        text = pattern.sub(lambda m: m.group(1) + block + '\n' + m.group(3), text)
    return text, missing


def main(argv=None) -> int:
    """Rewrite the generated blocks, or with ``--check`` report whether any is stale."""
    argv = sys.argv[1:] if argv is None else argv
    check = '--check' in argv
    problems = []
    for relative, blocks in TARGETS.items():
        path = ROOT / relative
        if not path.exists():
            problems.append(f'{relative}: missing (it holds the blocks {", ".join(blocks)})')
            continue
        text = path.read_text()
        new, missing = render(text, blocks)
        for name in missing:
            problems.append(f'{relative}: block {name} is not there exactly once '
                            f'(<!-- BEGIN:{name} --> ... <!-- END:{name} -->)')
        if new != text:
            if check:
                problems.append(f'{relative}: stale; run python tools/update_readme.py')
            else:
                path.write_text(new)
    for problem in problems:
        print(problem, file=sys.stderr)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
