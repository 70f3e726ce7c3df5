"""Regenerate the pictures in docs/images from the library (run by hand)."""

from pathlib import Path

from somabot.viz import legibility
from somabot.viz import rotation_plots as rp
from somabot.viz.workspace_plots import plot_workspace

OUT = Path(__file__).parent / "images"


def main() -> None:
    OUT.mkdir(exist_ok=True)
    # At the dpi the figures are drawn for (text 10 px or more at natural size).
    for name, fig in (("orientations", rp.plot_orientations()), ("table1", rp.plot_table1()),
                      ("route_1_17", rp.plot_route((1, 17))),
                      ("conventions", rp.plot_conventions()), ("workspace", plot_workspace())):
        (OUT / f"{name}.png").write_bytes(legibility.png(fig))


if __name__ == "__main__":
    main()
