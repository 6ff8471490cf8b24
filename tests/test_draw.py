"""Static pictures: the robot drawing (every robot, through the contract), ``hexa evaluate --plot`` and a run
directory's ``front.png``; the CLI's errors for unusable paths (exit status 2, one line)."""
import numpy as np
import pytest
from matplotlib.image import imread

from hexa_sym.cli import main
from hexa_sym.draw import front_figure, front_png_bytes, robot_figure, save_robot_figure
from hexa_sym.errors import InvalidDesignError
from hexa_sym.robots import ROBOTS, get_robot

from test_cli_errors import _one_error_line

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _valid_png(path):
    assert path.read_bytes()[:8] == PNG_MAGIC
    img = imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    assert img[..., :3].std() > 0.01              # not a blank canvas


@pytest.mark.parametrize("name", list(ROBOTS))
def test_robot_drawing(name, tmp_path):
    e = get_robot(name)
    model, design = e.model(), e.design.parse(e.example)
    pose = model.default_pose() + np.array([0.01, -0.02, 0.0, 0.05, -0.03, 0.1])
    fig = robot_figure(design, pose)
    ax = fig.axes[0]
    # one polyline per leg through its joints (then the three platform axes), at the contract's joints
    pts = model.joint_positions(design.params(), pose)[0]
    legs = [ln for ln in ax.lines if len(ln.get_data_3d()[0]) == model.chain_points][:model.n_legs]
    for ln, leg in zip(legs, pts):
        np.testing.assert_allclose(np.column_stack(ln.get_data_3d()), leg, atol=1e-15)
    assert len(ax.lines) == model.n_legs + 3
    path = save_robot_figure(design, tmp_path / f"{name}.png", pose)
    _valid_png(path)


def test_front_figure_and_bad_input(tmp_path):
    F = np.column_stack([np.linspace(0.43, 0.46, 12), np.linspace(0.081, 0.069, 12)])
    (tmp_path / "f.png").write_bytes(front_png_bytes(F, title="twelve points"))
    _valid_png(tmp_path / "f.png")
    assert len(front_figure(np.random.default_rng(0).uniform(size=(5, 3)), ("a", "b", "c")).axes) == 3
    assert len(front_figure(np.zeros((0, 2))).axes) == 1
    with pytest.raises(ValueError, match="objectives"):
        front_figure(F, ("eta_J",))
    with pytest.raises(InvalidDesignError, match="design object"):
        robot_figure("r_B=0.2")


@pytest.mark.parametrize("name", list(ROBOTS))
def test_evaluate_plot(name, tmp_path, capsys):
    e = get_robot(name)
    out = tmp_path / "robot.png"
    assert main(["evaluate", "--robot", name, "--design", e.example, "--pose", "0.01,0,0.3,2,0,5",
                 "--plot", str(out)]) == 0
    _valid_png(out)
    assert main(["evaluate", "--robot", name, "--design", e.example, "--grid", "2", "--plot", str(out)]) == 0
    _valid_png(out)


@pytest.mark.parametrize("target, words", [("missing/robot.png", ["does not exist"]),
                                           ("robot.txt", [".png"]), ("sub.png", ["folder"])])
def test_evaluate_plot_errors(target, words, tmp_path, capsys):
    e = get_robot("hexa")
    (tmp_path / "sub.png").mkdir()
    path = str(tmp_path / target)
    assert main(["evaluate", "--design", e.example, "--plot", path]) == 2
    _one_error_line(capsys, "--plot", *words)
    assert capsys.readouterr().out == ""         # refused before any work


def test_run_directory_has_front_png(tmp_path):
    from hexa_sym import optimize
    from test_runner import BACKEND, SMALL_MOBA
    r = optimize("moba-paper", budget=200, seed=1, out=tmp_path / "run", backend=BACKEND, **SMALL_MOBA)
    _valid_png(tmp_path / "run" / "front.png")
    assert len(r.F) >= 1
