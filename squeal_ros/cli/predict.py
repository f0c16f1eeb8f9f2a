"""``squeal-predict``: run one squeal prediction from a params file, without ROS."""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from ..config import ConfigError
from ..model import Prediction, Predictor
from .common import add_config_arguments, config_from_args, fail

JSON_KEYS = ('mode', 'frequency_hz', 'root_frequency_hz', 'growth_rate_per_s',
             'amplitude_m_s', 'amplitude_pp_m_s', 'sound_power_level_db',
             'sound_power_level_dba')


def _num(x: float, fmt: str) -> str:
    return format(x, fmt) if math.isfinite(x) else 'n/a'


def format_table(pred: Prediction) -> str:
    """Human-readable table of the unstable frequencies."""
    lin = pred.linearisation
    lines = [f'steady slip {lin.v0:.4f} m/s, mu {lin.mu0:.4f}, negative damping c = '
             f'{lin.c:.4g} N s/m, mu_N = {lin.mu_N:.4f}, saturation x = {lin.saturation:.2f}']
    if not pred.unstable:
        lines.append('no unstable frequency (stable)')
        return '\n'.join(lines)
    lines.append(f'{"mode":>5} {"f [Hz]":>9} {"root [Hz]":>9} {"growth [1/s]":>12} '
                 f'{"v 0-pk [m/s]":>12} {"v p-p [m/s]":>11} {"L_W [dB]":>9} {"L_WA [dB]":>9}')
    for u in pred.unstable:
        lines.append(f'{u.mode:>5} {u.frequency_hz:9.2f} {_num(u.root_frequency_hz, "9.2f")} '
                     f'{_num(u.growth_rate_per_s, "12.1f")} {_num(u.amplitude_m_s, "12.4f")} '
                     f'{_num(u.amplitude_pp_m_s, "11.4f")} '
                     f'{_num(u.sound_power_level_db, "9.1f")} '
                     f'{_num(u.sound_power_level_dba, "9.1f")}')
    lines.append(f'total L_W {_num(pred.total_sound_power_level_db, ".1f")} dB re 1 pW, '
                 f'L_WA {_num(pred.total_sound_power_level_dba, ".1f")} dB(A); conservative '
                 f'estimate (largest limit cycle): {pred.unstable[pred.conservative].mode} '
                 f'{_num(pred.max_amplitude_m_s, ".4f")} m/s')
    return '\n'.join(lines)


def to_json(pred: Prediction) -> dict:
    """The JSON object of ``--json``: ``unstable`` list, totals and the full result."""
    full = pred.to_dict()
    unstable = [{k: u[k] for k in JSON_KEYS} | {'limit_cycle_frequency_hz':
                                                u['limit_cycle_frequency_hz'],
                                                'slip_amplitude_m_s': u['slip_amplitude_m_s']}
                for u in full['unstable']]
    return {'unstable': unstable,
            'total_sound_power_level_db': full['total_sound_power_level_db'],
            'total_sound_power_level_dba': full['total_sound_power_level_dba'],
            'sound_power_level_db': full['sound_power_level_db'],
            'max_amplitude_m_s': full['max_amplitude_m_s'],
            'details': full}


def export_curves(predictor: Predictor, out: Path) -> list:
    """Write mobilities.csv, friction.csv and nyquist.csv into ``out``; returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    c = predictor.curves()
    f = c['frequency_hz']
    files = []

    def write(name, header, cols):
        p = out / name
        with p.open('w', newline='') as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for row in np.column_stack(cols):
                w.writerow([f'{v:.9g}' for v in row])
        files.append(p)

    mob = ['Y_tt', 'Y_tn', 'Y_nn', 'Y_wheel_tt', 'Y_wheel_nn', 'Y_rail_lateral',
           'Y_rail_vertical']
    write('mobilities.csv', ['frequency_hz'] + [f'{k}_{p}' for k in mob for p in ('re', 'im')],
          [f] + [part for k in mob for part in (c[k].real, c[k].imag)])
    write('nyquist.csv', ['frequency_hz', 'G_re', 'G_im'], [f, c['G'].real, c['G'].imag])
    write('friction.csv', ['slip_velocity_m_s', 'creepage', 'mu', 'force_ratio'],
          [c['slip_velocity'], c['creepage'], c['mu'], c['force_ratio']])
    return files


def main(argv=None) -> int:
    """Entry point of ``squeal-predict``."""
    ap = argparse.ArgumentParser(prog='squeal-predict', description=__doc__)
    add_config_arguments(ap)
    ap.add_argument('--json', action='store_true', help='print a JSON object instead of a table')
    ap.add_argument('--export-curves', metavar='DIR',
                    help='write CSV files of mobilities, friction curve and Nyquist locus')
    args = ap.parse_args(argv)
    try:
        cfg = config_from_args(args)
        predictor = Predictor(cfg)
        pred = predictor.predict()
    except ConfigError as exc:
        fail(str(exc))
    if args.json:
        json.dump(to_json(pred), sys.stdout, indent=2)
        print()
    else:
        print(format_table(pred))
    if args.export_curves:
        for p in export_curves(predictor, Path(args.export_curves)):
            print(f'wrote {p}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
