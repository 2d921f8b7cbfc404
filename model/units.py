"""Unit conversions, one home for the whole project: degrees and radians."""

from __future__ import annotations

import math

#: Radians per degree: multiply a value in degrees by this to get radians.
DEG2RAD = math.pi / 180.0
#: Degrees per radian: multiply a value in radians by this to get degrees.
RAD2DEG = 180.0 / math.pi
