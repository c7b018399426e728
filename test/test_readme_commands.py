"""Every command the README runs through ``tools/with_env.sh`` exists in that environment."""

import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _documented_commands():
    words = set()
    for line in (ROOT / 'README.md').read_text().splitlines():
        match = re.search(r'tools/with_env\.sh\s+(?:nice\s+(?:-n\s*\d+\s+)?)?([\w./-]+)', line)
        if match:
            words.add(match.group(1))
    return sorted(words)


def test_readme_documents_with_env_commands():
    assert 'plume-launch' in _documented_commands()


@pytest.mark.parametrize('word', _documented_commands())
def test_documented_command_resolves(word):
    """``tools/with_env.sh WORD`` finds WORD (a console script, python, make target tool)."""
    result = subprocess.run([str(ROOT / 'tools' / 'with_env.sh'), 'bash', '-c',
                             f'command -v {word}'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, f'{word}: not found by tools/with_env.sh ({result.stderr})'


def test_readme_generated_blocks_are_current():
    """The missions, results, bench and parameter blocks match their sources of truth."""
    import sys
    result = subprocess.run([sys.executable, str(ROOT / 'tools' / 'update_readme.py'),
                             '--check'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
