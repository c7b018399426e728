"""The acoustic ranging payload codec, re-exported from its home in ``sensor_drivers``.

The codec (4-byte Micron blocks: request with the follower's odour/depth, reply with the
leader's heading in one byte (11.2.3) and s_cw/s_v (26.1-26.2)) moved to
:mod:`sensor_drivers.core.acoustic_payload` so that the modem driver, the tracer (marine
leader mode) and the follower share it without a package dependency cycle.
"""

from sensor_drivers.core.acoustic_payload import *  # noqa: F401,F403
from sensor_drivers.core.acoustic_payload import (  # noqa: F401
    _FLAG_A, _FLAG_B, _check_address, _check_finite, _encode_scale, _open, _seal)
