"""Regenerate the generated blocks of README.md from their sources of truth.

Blocks are delimited by ``<!-- BEGIN:name -->`` / ``<!-- END:name -->``:

* ``missions``: one row per ``config/missions/*.yaml`` (name, scenario, robots, description);
* ``parameters``: the parameter sections of every package README (``src/*/README.md``);
* ``bench``: ``results/bench.json``;
* ``results``: the committed result tables (``results/*.csv``) as markdown.

``python tools/update_readme.py`` rewrites README.md; ``--check`` exits 1 if it is stale.
"""

from __future__ import annotations

import csv
import json
import pathlib
import re
import sys

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
RESULT_TABLES = [
    ('results/tracer_table18_1.csv', 'Table 18.1 reproduced (headless, wind tunnel)'),
    ('results/tracer_table20_1.csv', 'Table 20.1 reproduced (headless, Webots 3D)'),
    ('results/tracer_table20_1_paired.csv',
     'Table 20.1, paired on the seed: final error 3D minus 2D (95 % t interval)'),
    ('results/follower.csv', 'Range-based follower (headless, Part III and V)'),
    ('results/eval_summary.csv', 'Method comparison (make eval)'),
    ('results/missions.csv', 'Every mission through the launcher in the ROS graph'),
]


def missions_block() -> str:
    """Return the missions table."""
    rows = ['| mission | scenario | robots (platform, role) | what it shows |',
            '|---|---|---|---|']
    for path in sorted((ROOT / 'config' / 'missions').glob('*.yaml')):
        mission = yaml.safe_load(path.read_text())['mission']
        robots = ', '.join(f"{r['name']} ({r['platform']}, {r['role']})"
                           for r in mission['robots'])
        rows.append(f"| `{path.stem}` | {mission['world']['scenario']} | {robots} | "
                    f"{mission.get('description', '')} |")
    return '\n'.join(rows)


def parameters_block() -> str:
    """Return the parameter sections of the package READMEs, headings demoted."""
    parts = []
    for readme in sorted(ROOT.glob('src/*/README.md')):
        text = readme.read_text()
        match = re.search(r'^## Parameters[^\n]*\n(.*?)(?=^## |\Z)', text, re.S | re.M)
        if not match:
            continue
        body = re.sub(r'^### ', '#### ', match.group(1), flags=re.M).strip()
        title = re.search(r'^## Parameters[^\n]*', text, re.M).group(0)[3:]
        parts.append(f'### {readme.parent.name}: {title}\n\n'
                     f'(from [`{readme.relative_to(ROOT)}`]({readme.relative_to(ROOT)}))\n\n'
                     f'{body}')
    return '\n\n'.join(parts)


def bench_block() -> str:
    """Return results/bench.json as a table."""
    path = ROOT / 'results' / 'bench.json'
    if not path.exists():
        return '_No benchmark run yet: `make bench`._'
    data = json.loads(path.read_text())
    rows = ['| figure | value |', '|---|---|']
    rows += [f'| `{k}` | {v} |' for k, v in sorted(data.items())]
    return '\n'.join(rows)


def results_block() -> str:
    """Return every committed result CSV as a markdown table."""
    parts = []
    for relative, title in RESULT_TABLES:
        path = ROOT / relative
        if not path.exists():
            parts.append(f'**{title}**: not generated yet (`{relative}`).')
            continue
        with open(path, newline='') as handle:
            rows = list(csv.reader(handle))
        if not rows:
            continue
        header, body = rows[0], rows[1:]
        lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
        for row in body:
            lines.append('| ' + ' | '.join(_short(c) for c in row) + ' |')
        parts.append(f'**{title}** (`{relative}`)\n\n' + '\n'.join(lines))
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


BLOCKS = {'missions': missions_block, 'parameters': parameters_block, 'bench': bench_block,
          'results': results_block}


def render(text: str) -> str:
    """Return ``text`` with every generated block replaced."""
    for name, builder in BLOCKS.items():
        pattern = re.compile(rf'(<!-- BEGIN:{name} -->\n)(.*?\n)?(<!-- END:{name} -->)', re.S)
        block = builder()
        text = pattern.sub(lambda m: m.group(1) + block + '\n' + m.group(3), text)
    return text


def main(argv=None) -> int:
    """Rewrite README.md, or with ``--check`` report whether it is stale."""
    argv = sys.argv[1:] if argv is None else argv
    readme = ROOT / 'README.md'
    text = readme.read_text()
    new = render(text)
    if '--check' in argv:
        if new != text:
            print('README.md is stale: run python tools/update_readme.py', file=sys.stderr)
            return 1
        return 0
    readme.write_text(new)
    return 0


if __name__ == '__main__':
    sys.exit(main())
