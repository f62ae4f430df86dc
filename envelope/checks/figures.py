"""One figure per verification case (``plot_case``), saved as PNG for the ``envelope verify`` report."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from envelope.checks.case import Case, energy_momentum
from envelope.planet import EARTH
from envelope.simulate import plot_trajectories


def _wrap(text, width=150):
    return "\n".join(textwrap.wrap(text, width))


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path, plt):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _orbit(case: Case, path: Path):
    """Orbit in the plane and its energy (ellipse) or conservation drifts (circular orbit)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    for label, tr in case.trajectories.items():
        X = tr.at(np.linspace(0.0, tr.tf, 721))  # dense output for a smooth orbit
        r = (EARTH.radius + X[2]) / 1e3
        axes[0].plot(r * np.sin(X[3]), r * np.cos(X[3]), label=label)
        if case.name == "ellipse":
            axes[1].plot(tr.t, 0.5 * tr.m * tr.V**2 / 1e12, label="kinetic")
            axes[1].plot(tr.t, -EARTH.mu * tr.m / (EARTH.radius + tr.h) / 1e12, label="potential")
            E, _ = energy_momentum(tr)
            axes[1].plot(tr.t, E * tr.m / 1e12, label="total")
            axes[1].set_ylabel("energy [TJ]")
        else:
            E, H = energy_momentum(tr)
            axes[1].semilogy(tr.t, np.abs(E / E[0] - 1) + 1e-18, label=f"{label}: energy")
            axes[1].semilogy(tr.t, np.abs(H / H[0] - 1) + 1e-18, "--", label=f"{label}: ang. momentum")
            axes[1].set_ylabel("relative drift [-]")
    earth = np.linspace(0, 2 * np.pi, 361)
    axes[0].fill(EARTH.radius / 1e3 * np.sin(earth), EARTH.radius / 1e3 * np.cos(earth), color="0.85")
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("x [km]")
    axes[0].set_ylabel("y [km]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
    fig.suptitle(_wrap(f"{case.name}: {case.note}"), fontsize=9)
    _save(fig, path, plt)


def _terminal_speed(case: Case, path: Path):
    plt = _pyplot()
    tr = case.trajectories["drag only"]
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(tr.V, tr.h / 1e3, label="simulated")
    ax.plot(case.extra["v_t"], tr.h / 1e3, "--", label="local terminal speed")
    ax.plot(case.extra["v_qs"], tr.h / 1e3, ":", label="quasi-steady (density-gradient corrected)")
    ax.set_xscale("log")
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("altitude [km]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title(_wrap(case.note, 90), fontsize=8)
    _save(fig, path, plt)


def _planar_vs_3d(case: Case, path: Path):
    plt = _pyplot()
    tr, t, X3, m3 = case.trajectories["planar"], case.extra["t"], case.extra["X3"], case.extra["m3"]
    fig, ax = plt.subplots(figsize=(7, 5))
    for ours, theirs in (("h", "h"), ("V", "v"), ("gamma", "gamma"), ("theta", "phi")):
        b = X3[m3.state_index(theirs)]
        ax.semilogy(t, np.abs(tr.states[ours][: t.size] - b) / np.max(np.abs(b)) + 1e-18, label=ours)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("|planar - 3D| / max|3D| [-]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    ax.set_title(_wrap(case.note, 90), fontsize=8)
    _save(fig, path, plt)


def _pitch_kinematics(case: Case, path: Path):
    plt = _pyplot()
    tr = case.trajectories["pitch"]
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(tr.t, np.degrees(tr.alpha), label="alpha (q = 0)")
    ax.plot(tr.t, np.degrees(2 * np.pi * tr.t / tr.tf), "--", label="orbital rate x t")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle of attack [deg]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    _save(fig, path, plt)


def _hover(case: Case, path: Path):
    plt = _pyplot()
    tr = case.trajectories["hover"]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5))
    axes[0].plot(tr.t, tr.h - tr.h[0])
    axes[0].set_ylabel("altitude change [m]")
    axes[1].plot(tr.t, tr.m, label="simulated")
    axes[1].set_ylabel("mass [kg]")
    axes[2].plot(tr.t, tr.controls["mdot"])
    axes[2].set_ylabel("mass flow [kg/s]")
    for ax in axes:
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    fig.suptitle(_wrap(case.note), fontsize=9)
    _save(fig, path, plt)


#: Case name -> figure (any other case: the six standard trajectory panels).
FIGURES = {"circular_orbit": _orbit, "ellipse": _orbit, "terminal_speed": _terminal_speed,
           "planar_vs_3d": _planar_vs_3d, "pitch_kinematics": _pitch_kinematics, "thrust_and_hover": _hover}


def plot_case(case: Case, path: Path) -> None:
    """Draw ``case``'s figure into ``path`` (PNG)."""
    figure = FIGURES.get(case.name)
    if figure is not None:
        figure(case, path)
        return
    _pyplot()
    plot_trajectories(list(case.trajectories.values()), list(case.trajectories), path=path,
                      title=f"{case.name}: {case.note}")
