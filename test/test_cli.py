"""Command-line tools: squeal-predict (table, JSON, curves, errors) and the paper benchmark."""

import csv
import json

import pytest

from squeal_ros.cli import paper_benchmark, predict
from squeal_ros.config import SquealConfig


def test_predict_json(capsys):
    assert predict.main(['--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert [u['mode'] for u in out['unstable']] == ['0L1', '0L2', '0L3', '0L4']
    for u in out['unstable']:
        assert set(predict.JSON_KEYS) <= set(u)
        assert u['amplitude_pp_m_s'] == pytest.approx(2 * u['amplitude_m_s'])
    assert out['total_sound_power_level_db'] > max(u['sound_power_level_db']
                                                   for u in out['unstable'])


def test_predict_table_and_set(capsys):
    assert predict.main(['--set', 'friction.law=constant', '--set', 'track.model=rigid']) == 0
    assert 'no unstable frequency' in capsys.readouterr().out
    assert predict.main(['--set', 'track.model=rigid']) == 0
    out = capsys.readouterr().out
    assert '0L2' in out and '677.00' in out


@pytest.mark.parametrize('args, text', [
    (['--set', 'track.model=floating'], "track.model = 'floating'"),
    (['--set', 'kinematics.normal_load=-5'], 'kinematics.normal_load'),
    (['--set', 'friction.decay=nan'], 'must be finite'),
    (['--set', 'oops'], 'expected NAME=VALUE'),
    (['--config', '/nonexistent/params.yaml'], 'file not found'),
])
def test_predict_errors_are_clear(capsys, args, text):
    with pytest.raises(SystemExit) as exc:
        predict.main(args)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith('error: ') and text in err and 'Traceback' not in err


def test_export_curves(tmp_path, capsys):
    assert predict.main(['--export-curves', str(tmp_path)]) == 0
    with (tmp_path / 'nyquist.csv').open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) > 1000 and float(rows[0]['frequency_hz']) == pytest.approx(20.0)
    with (tmp_path / 'mobilities.csv').open() as fh:
        head = next(csv.reader(fh))
    assert 'Y_tt_re' in head and 'Y_rail_vertical_im' in head
    with (tmp_path / 'friction.csv').open() as fh:
        fr = list(csv.DictReader(fh))
    assert float(fr[0]['mu']) == pytest.approx(0.3)


def test_paper_benchmark_rows():
    rows = paper_benchmark.run_cases(SquealConfig())
    rigid = [r for r in rows if r['track'] == 'rigid' and r['friction'] == 'falling']
    assert all(abs(r['diff_vibratec_hz']) <= 1.0 for r in rigid)
    assert not [r for r in rows if r['track'] == 'rigid' and r['friction'] == 'constant']
    text = paper_benchmark.format_rows(rows)
    assert 'Table 4' in text and '0.4293' in text
