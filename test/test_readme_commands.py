"""What the README and the docs tell a reader to run exists, and their links lead somewhere.

Covers ``README.md``, ``docs/*.md`` and ``results/README.md``: every command run through
``tools/with_env.sh`` resolves in that environment, every ``make`` target is in the Makefile,
every ``python -m`` module and ``python tools/...`` script of the project exists, every option
shown on a project command line is one that command accepts (its ``--help``), every relative
link points to an existing file (and heading), the generated blocks are current and the README
stays one page.
"""

import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOCUMENTS = sorted([ROOT / 'README.md', ROOT / 'results' / 'README.md',
                    *(ROOT / 'docs').glob('*.md')])
README_MAX_LINES = 200
PROJECT_PACKAGES = sorted(p.name for p in (ROOT / 'src').iterdir() if (p / 'package.xml').exists())
#: console scripts whose ``--help`` prints their options and exits (``plume-record`` takes
#: ``-h`` and its ROS parameters after ``--ros-args``)
HELP_SCRIPTS = ('plume-launch', 'plume-run', 'plume-analyze', 'plume-record')
INVOCATION = re.compile(
    r'(?<![\w-])(' + '|'.join(map(re.escape, HELP_SCRIPTS)) +
    r'|python -m (?:' + '|'.join(PROJECT_PACKAGES) + r')\.[\w.]+)(?![\w-])(.*)')


def _rel(path: pathlib.Path) -> str:
    return str(path.relative_to(ROOT))


def _code_fragments(path: pathlib.Path):
    """Yield the code of a markdown file: fenced lines (``\\`` continuations joined), and the
    inline code spans of each paragraph (a span may cross a line break)."""
    fenced, pending, prose = False, '', []
    for line in path.read_text().splitlines() + ['']:
        if line.lstrip().startswith('```'):
            fenced = not fenced
            continue
        if fenced:
            if line.rstrip().endswith('\\'):
                pending += line.rstrip()[:-1] + ' '
                continue
            yield pending + line
            pending = ''
        elif line.strip():
            prose.append(line)
        else:
            yield from re.findall(r'`([^`]+)`', ' '.join(prose))
            prose = []


def _fragments():
    return [(path, code) for path in DOCUMENTS for code in _code_fragments(path)]


def _with_env_words():
    words = set()
    for _, code in _fragments():
        for match in re.finditer(r'tools/with_env\.sh\s+(?:nice\s+(?:-n\s*\d+\s+)?)?([\w./-]+)',
                                 code):
            if not match.group(1).isupper():       # CMD, a placeholder
                words.add(match.group(1))
    return sorted(words)


def _make_targets():
    return sorted({m.group(1) for _, code in _fragments()
                   for m in re.finditer(r'(?<![\w-])make ([a-z][\w-]*)', code)})


def _modules():
    return sorted({m.group(1) for _, code in _fragments()
                   for m in re.finditer(r'python -m ([\w.]+)', code)
                   if m.group(1).split('.')[0] in PROJECT_PACKAGES})


def _options():
    """Return ``{command: {option: first document showing it}}`` of the project commands."""
    found = {}
    for path, code in _fragments():
        for match in INVOCATION.finditer(code):
            command, rest = match.group(1), match.group(2)
            rest = rest.split('--ros-args')[0]
            rest = re.split(r'\s(?:&&|\|\||;)\s|\s\|\s', rest)[0]
            for option in re.findall(r'(?<![\w-])(--[a-z][a-z-]*)', rest):
                found.setdefault(command, {}).setdefault(option, _rel(path))
    return found


def test_the_documents_show_the_main_commands():
    """The parsers see the commands the README is about (a broken parser finds nothing)."""
    assert {'plume-launch', 'plume-run', 'plume-analyze'} <= set(_with_env_words())
    assert {'demo', 'test'} <= set(_make_targets())
    assert {'--headless', '--seeds', '--set'} <= set(_options()['plume-run'])
    assert 'plume_bringup.experiments' in _modules()


@pytest.mark.parametrize('word', _with_env_words())
def test_documented_command_resolves(word):
    """``tools/with_env.sh WORD`` finds WORD (a console script, python, a tool)."""
    result = subprocess.run([str(ROOT / 'tools' / 'with_env.sh'), 'bash', '-c',
                             f'command -v {word}'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, f'{word}: not found by tools/with_env.sh ({result.stderr})'


def test_documented_make_targets_exist():
    """Every ``make TARGET`` of the documents is a target of the Makefile."""
    makefile = (ROOT / 'Makefile').read_text()
    targets = set(re.findall(r'^([a-z][\w-]*)\s*:(?!=)', makefile, re.M))
    missing = [t for t in _make_targets() if t not in targets]
    assert not missing, f'make targets documented but not in the Makefile: {missing}'


def test_documented_modules_and_scripts_exist():
    """Every ``python -m <project module>`` and ``python tools/X.py`` names a source file."""
    missing = []
    for module in _modules():
        parts = module.split('.')
        candidates = [ROOT / 'src' / parts[0] / pathlib.Path(*parts).with_suffix('.py'),
                      ROOT / 'src' / parts[0] / pathlib.Path(*parts) / '__main__.py']
        if not any(c.exists() for c in candidates):
            missing.append(module)
    for _, code in _fragments():
        for script in re.findall(r'python (tools/[\w./-]+\.py)', code):
            if not (ROOT / script).exists():
                missing.append(script)
    assert not missing, f'documented but absent: {missing}'


@pytest.mark.parametrize('command', sorted(_options()))
def test_documented_options_are_accepted(command, ros_env):
    """Every option shown on a command line of the documents is in that command's ``--help``."""
    argv = command.split() if command.startswith('python') else [command]
    result = subprocess.run([str(ROOT / 'tools' / 'with_env.sh'), *argv, '--help'],
                            capture_output=True, text=True, timeout=120, env=ros_env)
    assert result.returncode == 0 and 'usage:' in result.stdout, result.stdout + result.stderr
    accepted = set(re.findall(r'(?<![\w-])(--[a-z][a-z-]*)', result.stdout))
    unknown = {o: where for o, where in _options()[command].items() if o not in accepted}
    assert not unknown, f'{command} does not accept {unknown} (option: document)'


def _slug(heading: str) -> str:
    """Return the anchor GitHub gives a markdown heading."""
    text = re.sub(r'[`*]', '', heading.strip().lower())
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def _anchors(path: pathlib.Path):
    fenced, anchors = False, set()
    for line in path.read_text().splitlines():
        if line.lstrip().startswith('```'):
            fenced = not fenced
        elif not fenced and re.match(r'#{1,6} ', line):
            anchors.add(_slug(line.lstrip('#')))
    return anchors


def test_relative_links_resolve():
    """Every relative link of the documents points to an existing file (and heading)."""
    broken = []
    for path in DOCUMENTS:
        text = re.sub(r'```.*?```', '', path.read_text(), flags=re.S)
        for target in re.findall(r'\]\(([^)\s]+)\)', text):
            if re.match(r'[a-z]+:', target):
                continue
            file_part, _, anchor = target.partition('#')
            linked = (path.parent / file_part).resolve() if file_part else path
            if not linked.exists():
                broken.append(f'{_rel(path)}: {target} (no such file)')
            elif anchor and linked.suffix == '.md' and anchor not in _anchors(linked):
                broken.append(f'{_rel(path)}: {target} (no such heading)')
    assert not broken, '\n'.join(broken)


def test_documents_stay_inside_the_repository():
    """No document points outside the repository (a reader has only the repository)."""
    outside = [f'{_rel(p)}:{i}' for p in DOCUMENTS
               for i, line in enumerate(p.read_text().splitlines(), 1)
               if re.search(r'\.\./shared|shared/facts|shared/design', line)]
    assert not outside, outside


OUTSIDE_REFERENCE = re.compile(r'\.\./shared/|shared/(?:facts|design|seed)\b|\bfacts? files?\b'
                               r'|\bfacts \u00a7', re.I)


def test_sources_stay_inside_the_repository():
    """No code, test, tool or configuration file cites a file outside the repository; outside
    facts are written up in ``docs/sources.md`` with their public sources."""
    suffixes = {'.py', '.md', '.yaml', '.yml', '.sh', '.txt', '.in', '.cfg', '.xml', '.example'}
    files = [ROOT / 'Makefile', ROOT / 'requirements.in', ROOT / 'conftest.py']
    for tree in ('src', 'tools', 'test', 'config'):
        files += [p for p in (ROOT / tree).rglob('*')
                  if p.is_file() and p.suffix in suffixes and '__pycache__' not in p.parts]
    outside = [f'{_rel(p)}:{i}' for p in files if p.exists() and p != pathlib.Path(__file__)
               for i, line in enumerate(p.read_text(errors='replace').splitlines(), 1)
               if OUTSIDE_REFERENCE.search(line)]
    assert not outside, outside


def test_readme_is_one_page():
    """The README stays short; the details live one link away."""
    lines = (ROOT / 'README.md').read_text().count('\n')
    assert lines <= README_MAX_LINES, f'README.md has {lines} lines (> {README_MAX_LINES})'


def test_generated_blocks_are_current():
    """The generated blocks of the README, the docs and results/README.md are current."""
    result = subprocess.run([sys.executable, str(ROOT / 'tools' / 'update_readme.py'),
                             '--check'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
