"""README stays true: the parameter table is the one generated from the schema."""

from pathlib import Path

from squeal_ros.ros.parameters import parameter_table_markdown

README = Path(__file__).resolve().parents[1] / 'README.md'


def test_readme_parameter_table_matches_schema():
    text = README.read_text()
    begin, end = '<!-- parameter-table:begin -->\n', '<!-- parameter-table:end -->'
    assert begin in text and end in text
    table = text.split(begin, 1)[1].split(end, 1)[0]
    assert table == parameter_table_markdown(), (
        'README parameter table is out of date: regenerate it with squeal-parameter-table')


def test_readme_quick_start_scripts_exist():
    text = README.read_text()
    root = README.parent
    for script in ('scripts/predict.sh', 'scripts/test.sh'):
        assert f'./{script}' in text and (root / script).is_file()
    assert 'scripts/test.sh' in (root / '.ci' / 'run').read_text()
