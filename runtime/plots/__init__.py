"""Figures (matplotlib with the Agg backend, set here once: no display is needed).

- ``open_loop_figure``: the six panels of an open-loop plant run.
- ``campaign_figures``: a campaign's histograms, pass/fail scatter, envelopes over time, Theorem 1
  in flight and the rate sweep.
- ``envelope_figures``: the flight envelope's heat maps (no-trim points marked).
- ``margin_figures``: Nichols plots of the loops broken at each actuator, with the exclusion region.
- ``closed_loop_figures``: a closed-loop run's figures, numbered as the paper's Figs. 5-26.
- ``theorem1_figures``: the regions G0..G4 of eq. (13) (the paper's Fig. 1) and the choice of a (Fig. 3).
- ``figure_files``: a figure written to its file whole or not at all (a full disk: one error naming it).
"""

import matplotlib

matplotlib.use("Agg")
