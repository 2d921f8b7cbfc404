"""Linear stability margins of the loop broken at each actuator, at the paper's two flight conditions.

    python examples/margins_at_the_paper_points.py
"""

from __future__ import annotations

import runtime


def main() -> None:
    res = runtime.margins()
    for p in res.points:
        print(f"{p.point}: spectral radius {p.spectral_radius:.4f}, settled {p.settled}")
        for ch in p.channels:
            up = "-" if ch.gain_margin_up_dB is None else f"{ch.gain_margin_up_dB:+.1f} dB"
            down = "-" if ch.gain_margin_down_dB is None else f"{ch.gain_margin_down_dB:+.1f} dB"
            print(f"  {ch.channel:13s} GM up {up:>9s}  GM down {down:>9s}  PM {ch.phase_margin_deg:6.1f} deg  "
                  f"disk margin {ch.disk_margin:.3f}")


if __name__ == "__main__":
    main()
