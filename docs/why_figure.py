"""The README's picture: Example 1's exact step with the canceller and without it.

With the canceller: v = 2, C2 = 0.05 + 0.05 s (paper Fig. 4). Without: the same
PD scaled so that the loop has the same gain crossover (the plain PD alone is
unstable). Run: ``python docs/why_figure.py`` (writes docs/img/why.png).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fracapprox as fa  # noqa: E402


def main() -> None:
    G = fa.plants.example1()
    C1, P = fa.partial_cancel(G, 2)
    C2 = fa.pid(0.05, kd=0.05)
    t = np.linspace(0, 60, 6001)
    y_c = fa.closed_loop(G, C2 * C1).step(t).outputs["y"]
    w_gc = fa.margins(C2 * P).w_gc
    k = 1.0 / abs((C2 * G)(np.array([1j * w_gc]))[0])
    y_p = fa.closed_loop(G, k * C2).step(t).outputs["y"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.4), gridspec_kw={"width_ratios": [2, 1]})
    for a in ax:
        a.plot(t, y_c, label="with the canceller C1 (v = 2), C2 = 0.05 + 0.05 s")
        a.plot(t, y_p, "--", label=f"no canceller, {k:.3g} x C2 (same crossover)")
        a.axhline(0, color="k", lw=0.5)
        a.grid(alpha=0.3)
        a.set_xlabel("t (s)")
    ax[0].set_ylabel("y (exact step response)")
    ax[0].legend(fontsize=8, loc="lower right")
    ax[1].set_xlim(0, 1)
    ax[1].set_ylim(-0.02, 0.08)
    ax[1].set_title("the first second: the undershoot", fontsize=9)
    fig.suptitle("Example 1 (flexible arm, NMP zero at 8.21 rad/s), exact responses", fontsize=10)
    fig.tight_layout()
    out = Path(__file__).resolve().parent / "img" / "why.png"
    fig.savefig(out, dpi=100)
    print(f"undershoot with canceller {-100 * y_c.min():.2f} %, without {-100 * y_p.min():.2f} %; "
          f"-> {out}")


if __name__ == "__main__":
    main()
