"""plume_common.yaml_io.safe_load: yaml.safe_load's values and errors, with or without libyaml."""

import pathlib

import pytest
import yaml

from plume_common import yaml_io

CONFIG = pathlib.Path(__file__).resolve().parents[3] / 'config'


def test_the_config_files_read_as_yaml_safe_load_reads_them():
    """Every mission, parameter, formation and scenario file: the same values, the same types."""
    files = sorted(CONFIG.rglob('*.yaml'))
    assert len(files) > 20
    for path in files:
        text = path.read_text()
        assert repr(yaml_io.safe_load(text)) == repr(yaml.safe_load(text)), path


@pytest.mark.parametrize('fast', [True, False])
def test_values_and_errors_are_yaml_safe_load_s(monkeypatch, fast):
    """Scalars of every implicit type; an invalid document raises yaml.safe_load's error."""
    if not fast:
        monkeypatch.setattr(yaml_io, '_FAST_LOADER', None)        # PyYAML without libyaml
    text = 'a: 1\nb: 1.5e3\nc: .nan\nd: [yes, off, null, ~]\ne: "x"\nf: 2026-12-24\ng: 0x1f\n'
    assert repr(yaml_io.safe_load(text)) == repr(yaml.safe_load(text))
    assert yaml_io.safe_load('') is None
    for bad in ('a: [1, 2', 'a: b: c', 'key: !!python/object:os.system x'):
        with pytest.raises(yaml.YAMLError) as ours:
            yaml_io.safe_load(bad)
        with pytest.raises(yaml.YAMLError) as theirs:
            yaml.safe_load(bad)
        assert str(ours.value) == str(theirs.value) and type(ours.value) is type(theirs.value)
