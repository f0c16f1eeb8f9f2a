"""Physics core of squeal_ros: numpy/scipy, no ROS.

The pointwise contact laws (Hertz force, friction coefficient, SHE creep force) are numba
ufuncs, so that one definition serves numpy arrays here and scalars in the compiled
right-hand side of the time-domain model (``time_domain``).

Model chain (one module each): ``contact`` (Hertz, Mindlin, Kalker) -> ``friction`` and
``creep`` (falling/constant friction, Shen-Hedrick-Elkins, linearisation) -> ``wheel``
(modal mobility) + ``track`` (rail mobility) -> ``mobility`` (total contact mobility) ->
``stability`` (open loop, Nyquist crossings, complex roots) -> ``limit_cycle`` (power
balance) -> ``radiation`` (sound power); ``predictor`` ties them together with caching.
"""

from .predictor import Predictor
from .results import FrictionState, Instability, Kinematics, Prediction

__all__ = ['FrictionState', 'Instability', 'Kinematics', 'Prediction', 'Predictor']
