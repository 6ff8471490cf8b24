"""The table of module moves between versions of hexa_sym, so that old checkpoints still load.

A checkpoint is a pickle: it names every class by the module that defined it when it was written. When a
release moves a module, a checkpoint of the earlier release would no longer load, so each release that
moves modules adds its moves here, as data (old module path -> new module path), and
:func:`current_module` follows them to the module of this version. :class:`CompatUnpickler` is the
unpickler :mod:`hexa_sym.optim.runs.rundir` loads checkpoints with.

The tables are history, kept only so that run directories of earlier versions resume; nothing else
imports the old paths (there are no shim modules at them).
"""
from __future__ import annotations

import pickle

__all__ = ["MOVES", "MOVED_MODULES", "current_module", "CompatUnpickler"]

#: The module moves of each release, in order: (release, {module path before -> module path after}).
MOVES: tuple[tuple[str, dict[str, str]], ...] = (
    # 0.2.0: the flat package became layers (robots, compiled, indices, workspace, problems).
    ("0.2.0", {
        "hexa_sym.model": "hexa_sym.robots.hexa.model",
        "hexa_sym.design": "hexa_sym.robots.hexa.design",
        "hexa_sym.paper": "hexa_sym.robots.hexa.paper",
        "hexa_sym.options": "hexa_sym.robots.hexa.options",
        "hexa_sym.robots.hexa": "hexa_sym.robots.hexa.contract",
        "hexa_sym.robots.gough_stewart": "hexa_sym.robots.gough_stewart.model",
        "hexa_sym.poses": "hexa_sym.robots.poses",
        "hexa_sym.codegen": "hexa_sym.compiled.codegen",
        "hexa_sym.compile": "hexa_sym.compiled.compile",
        "hexa_sym.cache": "hexa_sym.compiled.cache",
        "hexa_sym.toolchain": "hexa_sym.compiled.toolchain",
        "hexa_sym.evaluator": "hexa_sym.compiled.evaluator",
        "hexa_sym.reduce": "hexa_sym.compiled.reduce",
        "hexa_sym.robots.generic_eval": "hexa_sym.compiled.generic",
        "hexa_sym.constraints": "hexa_sym.indices.constraints",
        "hexa_sym.capability": "hexa_sym.indices.capability",
        "hexa_sym.robots.robot_indices": "hexa_sym.indices.robot_indices",
        "hexa_sym.robots.robot_constraints": "hexa_sym.indices.robot_constraints",
        "hexa_sym.orientation": "hexa_sym.workspace.orientation",
        "hexa_sym.problem": "hexa_sym.problems.hexa_problem",
    }),
    # after 0.2.0: hexa_sym.optim split into algorithms, runs and benchmark.
    ("after 0.2.0", {
        **{f"hexa_sym.optim.moba{m}": f"hexa_sym.optim.algorithms.moba{m}"
           for m in ("", ".core", ".adaptive", ".arrays", ".sorting", ".termination", ".legacy", ".variants")},
        **{f"hexa_sym.optim.eps_ipopt{m}": f"hexa_sym.optim.algorithms.eps_ipopt{m}"
           for m in ("", ".callbacks", ".engine", ".models", ".nlp", ".parallel", ".smoothing", ".sweep")},
        "hexa_sym.optim.peers": "hexa_sym.optim.algorithms.peers",
        **{f"hexa_sym.optim.{m}": f"hexa_sym.optim.runs.{m}"
           for m in ("runner", "loop", "rundir", "run_files", "result", "options")},
        **{f"hexa_sym.optim.{m}": f"hexa_sym.optim.benchmark.{m}"
           for m in ("metrics", "compare", "compare_report", "compare_plots", "reference")},
        # one track: the contract robots' indices and constraints merged into the indices of every robot
        "hexa_sym.indices.robot_indices": "hexa_sym.indices",
        "hexa_sym.indices.robot_constraints": "hexa_sym.indices.constraints",
    }),
)


def current_module(module: str) -> str:
    """The module of this version that holds what ``module`` held in the release that wrote a pickle
    (``module`` itself if no release moved it), following every later move in order."""
    for _release, moves in MOVES:
        module = moves.get(module, module)
    return module


#: Every old module path of :data:`MOVES` -> its module in this version.
MOVED_MODULES: dict[str, str] = {old: current_module(old) for _release, moves in MOVES for old in moves}


class CompatUnpickler(pickle.Unpickler):
    """An unpickler that finds the classes of a pickle written by an earlier release (:data:`MOVED_MODULES`)."""

    def find_class(self, module, name):
        return super().find_class(MOVED_MODULES.get(module, module), name)
