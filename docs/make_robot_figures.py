"""Regenerate the pictures of docs/robot.md: ``MUJOCO_GL=egl python docs/make_robot_figures.py``."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from somabot.sim.render import frames  # noqa: E402
from somabot.sim.rotate import perform  # noqa: E402
from somabot.viz import legibility  # noqa: E402
from somabot.viz.robot_plots import run_figure  # noqa: E402

OUT = Path(__file__).resolve().parent / "images"


def main() -> None:
    run = perform(1, "YX1").run
    pics = frames(run, camera="interim", fps=2, width=400, height=300)
    picks = [6, 9, 11, 12, 14, 17]
    fig, axes = plt.subplots(1, len(picks), figsize=(3 * len(picks), 2.4))
    for ax, k in zip(axes, picks):
        ax.imshow(pics[min(k, len(pics) - 1)])
        ax.set_title(f"t = {k / 2:.1f} s", fontsize=9)
        ax.axis("off")
    fig.suptitle("YX1 from orientation 1 at the interim pedestal (measured: 18)")
    fig.tight_layout()
    fig.savefig(OUT / "robot_yx1.png", dpi=80)
    overview = frames(run, camera="overview", fps=1, width=640, height=480)[4]
    plt.imsave(OUT / "robot_overview.png", overview)
    (OUT / "robot_trajectories.png").write_bytes(legibility.png(run_figure(run)))


if __name__ == "__main__":
    main()
