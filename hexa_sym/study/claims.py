"""The paper's claims checked against the study's numbers."""
from __future__ import annotations


import numpy as np

from hexa_sym.robots.hexa.constraints import joint_spacing
from hexa_sym.robots.hexa.design import BOUNDS_LOWER, BOUNDS_UPPER
from hexa_sym.robots.hexa.paper import table2_point
from hexa_sym.study.compute import dominated_by, gap_to_front, make_claim, spearman


def check_claims(cfg, moba, eps, t2, stats, stats_ours, ref) -> list[dict]:
    C = []
    k = len(moba.F)
    C.append(make_claim("fig6-size", "paper §8", "MOBA ends with a Pareto front of 120 non-dominated designs",
                        f"{k} non-dominated designs after {moba.n_evals} evaluations (cap {cfg.budget})",
                        k >= 120, "≥ 120 designs within the evaluation cap", k))
    dom = dominated_by(eps.F, np.column_stack([t2["eta_J"], t2["eta_M"]])) if eps is not None and len(eps.F) \
        else np.zeros(len(t2["point"]), bool)
    gap = gap_to_front(eps.F, np.column_stack([t2["eta_J"], t2["eta_M"]])) if eps is not None and len(eps.F) \
        else np.full(len(t2["point"]), np.nan)
    C.append(make_claim("fig6-optimal", "paper §8 (implied)", "the Table 2 designs are Pareto-optimal",
                        f"{int(dom.sum())} of 9 re-evaluated Table 2 designs are dominated by the ε-IPOPT front; "
                        f"η_J shortfall at equal η_M up to {np.nanmax(gap) if np.isfinite(gap).any() else float('nan'):.4f}",
                        not dom.any(), "no Table 2 design (re-evaluated) dominated by the reference front",
                        int(dom.sum())))
    dJ, dM = t2["dev_J_pct"], t2["dev_M_pct"]
    C.append(make_claim("table2-eta_J", "docs/paper-study.md#table-2",
                        "η_J within 0.02 % of Table 2 for rows 2–9, row 1 about 0.15 % low",
                        f"rows 2–9 max |Δ| {np.max(np.abs(dJ[1:])):.3f} %, row 1 {dJ[0]:+.3f} %",
                        bool(np.max(np.abs(dJ[1:])) <= 0.02 and abs(dJ[0]) <= 0.2),
                        "|Δ| ≤ 0.02 % rows 2–9, ≤ 0.2 % row 1", dJ))
    C.append(make_claim("table2-eta_M", "docs/paper-study.md#table-2",
                        "η_M within 0.8 % of Table 2, trend +0.5 % (pt 1) to −0.8 % (pt 120)",
                        f"max |Δ| {np.max(np.abs(dM)):.3f} %, pt 1 {dM[0]:+.3f} %, pt 120 {dM[-1]:+.3f} %",
                        bool(np.max(np.abs(dM)) <= 0.8 and dM[0] > 0 > dM[-1]),
                        "|Δ| ≤ 0.8 % and Δ(pt 1) > 0 > Δ(pt 120)", dM))
    # Figs. 7–11, on our MOBA front and on the ε-IPOPT reference front
    fronts = [("", moba, "MOBA front")]
    if eps is not None and len(eps.F) >= 3:
        fronts.append(("-eps", eps, "ε-IPOPT front"))
    for sid, fr, who in fronts:
        FM, X = fr.F[:, 1], fr.X
        for j, name, text_rng in ((0, "r_B", "0.1698 … 0.2152"), (4, "l2", "0.3727 … 0.4492")):
            rho = spearman(X[:, j], FM)
            C.append(make_claim(f"fig{7 if j == 0 else 11}-{name}{sid}", "paper §8",
                                f"{name} trades the indices: rises ({text_rng} m) as η_M rises and η_J falls",
                                f"{who}: {name} {X[:, j].min():.4f} … {X[:, j].max():.4f} m, Spearman "
                                f"ρ({name}, η_M) = {rho:+.3f}",
                                bool(rho > 0.8), "Spearman ρ(parameter, η_M) > 0.8 along the front", rho))
        for j, fig, name, unit in ((1, 8, "r_P", "m"), (2, 9, "theta_P", "°"), (3, 10, "l1", "m")):
            tol = 0.05 * (BOUNDS_UPPER[j] - BOUNDS_LOWER[j])
            lo = float(X[:, j].min())
            C.append(make_claim(f"fig{fig}-{name}{sid}", "paper §8", f"{name} stays near its upper bound "
                                f"{BOUNDS_UPPER[j]:g} {unit} along the whole front",
                                f"{who}: {name} {lo:.4f} … {X[:, j].max():.4f} {unit}",
                                bool(lo >= BOUNDS_UPPER[j] - tol), f"every front design within 5 % of the range "
                                f"({tol:g} {unit}) of the upper bound", lo))
    # Figs. 12–13
    for sid, st, who in (("", stats, "Table 2 pt 60"), ("-ours", stats_ours, "our mid-front design")):
        J, M = st["inv_kJ"], st["inv_kM"]
        pj, pm = J["planes"], M["planes"]
        C.append(make_claim(f"fig12-centre-max{sid}", "paper §8", "1/k_J is highest at the centre of each plane",
                            f"{who}: argmax (x, y) [mm] per plane " + ", ".join(
                            f"({p['argmax_xy'][0] * 1e3:.0f}, {p['argmax_xy'][1] * 1e3:.0f})" for p in pj),
                            all(p["max_at_centre"] for p in pj), "argmax is the centre node of the map"))
        C.append(make_claim(f"fig12-global-max{sid}", "paper §8",
                            "the overall maximum of 1/k_J is at the centre of the lowest plane z = 0.25 m",
                            f"{who}: plane maxima " + ", ".join(f"{p['max']:.4f}" for p in pj) + " (z = 0.25, 0.30, 0.35)",
                            bool(J["global_max_plane_z"] == 0.25 and pj[0]["max_at_centre"]),
                            "largest plane maximum on z = 0.25 at its centre", J["global_max"]))
        if not sid:
            C.append(make_claim("fig12-max-value", "paper §8 (OCR garbled: '20.51')",
                                "1/k_J at the centre of z = 0.25 m is 0.51",
                                f"{pj[0]['centre']:.4f}", abs(pj[0]["centre"] - 0.51) <= 0.005,
                                "within ±0.005 (the two printed digits)", pj[0]["centre"]))
        means = [p["mean"] for p in pj]
        C.append(make_claim(f"fig12-means{sid}", "paper §8", "plane means of 1/k_J rise with height",
                            f"{who}: " + ", ".join(f"{m:.4f}" for m in means), bool(means[0] < means[1] < means[2]),
                            "mean(0.25) < mean(0.30) < mean(0.35)", means))
        C.append(make_claim(f"fig12-min{sid}", "paper §8", "the minimum of 1/k_J is at a far corner of z = 0.25 m",
                            f"{who}: minimum {J['global_min']:.4f} on z = {J['global_min_plane_z']:.2f} at (x, y) = "
                            f"({pj[0]['argmin_xy'][0] * 1e3:.0f}, {pj[0]['argmin_xy'][1] * 1e3:.0f}) mm on z = 0.25",
                            bool(J["global_min_plane_z"] == 0.25 and pj[0]["min_at_corner"]),
                            "smallest plane minimum on z = 0.25, at a corner", J["global_min"]))
        C.append(make_claim(f"fig13-centre-max{sid}", "paper §8", "1/k_M is highest at the centre of each plane",
                            f"{who}: argmax (x, y) [mm] per plane " + ", ".join(
                            f"({p['argmax_xy'][0] * 1e3:.0f}, {p['argmax_xy'][1] * 1e3:.0f})" for p in pm),
                            all(p["max_at_centre"] for p in pm), "argmax is the centre node of the map"))
        means = [p["mean"] for p in pm]
        C.append(make_claim(f"fig13-means{sid}", "paper §8", "plane means of 1/k_M fall with height",
                            f"{who}: " + ", ".join(f"{m:.4f}" for m in means), bool(means[0] > means[1] > means[2]),
                            "mean(0.25) > mean(0.30) > mean(0.35)", means))
        C.append(make_claim(f"fig12-13-nonsingular{sid}", "paper §8",
                            "no workspace pose is near a singularity (1/k_J ≥ 0.2, 1/k_M ≥ 0.04)",
                            f"{who}: min 1/k_J {J['global_min']:.4f}, min 1/k_M {M['global_min']:.4f} on the "
                            f"{st['n_per_axis']}² maps, {J['n_unreachable']} unreachable",
                            bool(J["global_min"] >= 0.2 and M["global_min"] >= 0.04 and J["n_unreachable"] == 0),
                            "on the fine maps"))
    # grid convergence (docs/robots/hexa.md#quadrature), Table 2 point 60
    i60 = ref["points"].index(60)
    nodes = ref["nodes"]
    j3 = nodes["n"].index(3)
    eJ3 = nodes["eta_J"][j3, i60]
    if 11 in nodes["n"]:
        eJ11 = nodes["eta_J"][nodes["n"].index(11), i60]
        d11 = (eJ11 / eJ3 - 1) * 100
        C.append(make_claim("grid-11", "docs/robots/hexa.md#quadrature",
                            "η_J rises about 5 % from 3³ to 11³ nodes",
                            f"pt 60: {eJ3:.4f} → {eJ11:.4f} ({d11:+.2f} %)", 3.5 <= d11 <= 6.5,
                            "+3.5 … +6.5 %", d11))
    dconv = (ref["reference"]["eta_J"][i60] / eJ3 - 1) * 100
    C.append(make_claim("grid-converged", "docs/robots/hexa.md#quadrature",
                        "η_J rises about 6–7 % from 3³ nodes to the continuous average",
                        f"pt 60: {eJ3:.4f} → {ref['reference']['eta_J'][i60]:.4f} ({dconv:+.2f} %, "
                        f"{ref['reference_grid']})", 5.0 <= dconv <= 7.5, "+5 … +7.5 %", dconv))
    # realistic joints
    x60 = table2_point(60).params()[None, :]
    sp = float(joint_spacing(x60)[0])
    C.append(make_claim("theta120-coincident", "docs/robots/hexa.md#constraints",
                        "at θ_P ≈ 120° the paper's optimum puts two platform joints "
                        "in one place", f"Table 2 pt 60: nearest platform/base joints {sp * 1e3:.3f} mm apart",
                        sp < 1e-3, "< 1 mm", sp))
    return C


def vs_front(eps, t2) -> dict:
    """The re-evaluated Table 2 designs against the ε-IPOPT reference front."""
    P = np.column_stack([t2["eta_J"], t2["eta_M"]])
    if eps is None or len(eps.F) == 0:
        return {"point": t2["point"], "dominated": None, "eta_J_gap": None}
    f = eps.F[np.argsort(eps.F[:, 1])]
    return {"point": t2["point"], "dominated": dominated_by(eps.F, P),
            "eta_J_front_at_eta_M": [float(np.interp(em, f[:, 1], f[:, 0])) if f[0, 1] <= em <= f[-1, 1]
                                     else None for em in P[:, 1]],
            "eta_J_gap": gap_to_front(eps.F, P)}


