"""Published numbers of the paper, to compare against (never to fit to).

Table 2 ("Magnitude of Control Efforts", Eq. 32) per law: surge, sway, yaw.
"""

from __future__ import annotations

PAPER_TABLE_2: dict[str, dict[str, float]] = {
    "cst": {"surge": 125.8380, "sway": 100.3250, "yaw": 17.5614},
    "st_tde": {"surge": 21.9514, "sway": 53.0196, "yaw": 6.0212},
    "ast_tde": {"surge": 14.2389, "sway": 46.7752, "yaw": 4.9560},
}
