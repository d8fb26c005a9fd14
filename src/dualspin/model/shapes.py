"""Tip-mass shape (k1, k2 of Eq 61) -> principal inertias, and rigid-body realisability.

Eq 61 defines k1 = (Iy - Iz)/Ix and k2 = (Iz - Ix)/Iy. They fix the inertia *ratios*:
with Ix = 1, Iy = (1 + k1)/(1 - k2) and Iz = (1 + k1 k2)/(1 - k2). The second moments
P_i = integral of x_i^2 dm follow from Ix = Py + Pz, Iy = Px + Pz, Iz = Px + Py; they are
positive exactly when |k1| < 1 and |k2| < 1, which is the realisable square.

A shape model turns the ratios into sizes: P_i = m * kappa * d_i^2 and V = nu * d_x d_y d_z
with V = m / rho, where d_i are the body's extents along x, y, z (the beam runs along y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualspin.errors import ParameterError


@dataclass(frozen=True)
class ShapeModel:
    """Homogeneous solid with P_i = m kappa_i d_i^2 and volume nu * d_x d_y d_z."""

    name: str
    kappa: tuple[float, float, float]
    nu: float
    description: str


SHAPE_MODELS: dict[str, ShapeModel] = {
    "box": ShapeModel("box", (1 / 12, 1 / 12, 1 / 12), 1.0, "rectangular box, full edges d_i"),
    "ellipsoid": ShapeModel(
        "ellipsoid", (1 / 5, 1 / 5, 1 / 5), 4.0 * np.pi / 3.0, "ellipsoid, semi-axes d_i"
    ),
    "elliptic_cylinder": ShapeModel(
        "elliptic_cylinder",
        (1 / 4, 1 / 12, 1 / 4),
        np.pi,
        "elliptic cylinder with its axis along the beam (y): semi-axes d_x, d_z, length d_y",
    ),
}

#: Eq 63: the paper's tip inertias at (k1, k2) = (0, -0.25), about 19.6 times those of a
#: 20 kg box of density 100 kg/m^3. ``eq63_anchored`` keeps the homogeneous-body dependence
#: on (k1, k2) (common to all three models) and fixes its scale by this point, so that the
#: paper's Eq 63 lies on the map; it is the reading under which Figs 3-4 can be compared.
EQ63_ANCHOR = {"k1": 0.0, "k2": -0.25, "inertia": (26.5, 21.2, 21.2)}
MODEL_NAMES = (*SHAPE_MODELS, "eq63_anchored")


def inertia_ratios(k1, k2):
    """Eq 61 inverted: (Ix, Iy, Iz) / Ix as arrays broadcast over k1, k2."""
    k1 = np.asarray(k1, dtype=float)
    k2 = np.asarray(k2, dtype=float)
    ix = np.ones(np.broadcast(k1, k2).shape)
    iy = (1.0 + k1) / (1.0 - k2)
    iz = (1.0 + k1 * k2) / (1.0 - k2)
    return ix, iy, iz


def shape_k(inertia) -> tuple[float, float]:
    """Eq 61: (k1, k2) from principal inertias (Ix, Iy, Iz)."""
    ix, iy, iz = (float(v) for v in inertia)
    return (iy - iz) / ix, (iz - ix) / iy


def tip_inertia(k1, k2, mass: float, density: float, model: str = "box"):
    """Principal inertias (Ix, Iy, Iz) [kg m^2] of a homogeneous tip of the given shape.

    Vectorised over k1, k2 (and over mass and density, broadcasting with them). Points
    outside the open square |k1|, |k2| < 1 are not realisable and give NaN; callers that
    need a mask use :func:`realisable_k`.
    """
    if model not in MODEL_NAMES:
        raise ParameterError(
            "tip.shape.model", f"unknown shape model {model!r}; choose one of {MODEL_NAMES}"
        )
    if model == "eq63_anchored":
        ref = tip_inertia(EQ63_ANCHOR["k1"], EQ63_ANCHOR["k2"], mass, density, "box")[0]
        scale = EQ63_ANCHOR["inertia"][0] / ref
        return tuple(scale * v for v in tip_inertia(k1, k2, mass, density, "box"))
    if not np.all(np.asarray(mass) > 0):
        raise ParameterError("tip.shape.mass", f"must be > 0, got {mass}")
    if not np.all(np.asarray(density) > 0):
        raise ParameterError("tip.shape.density", f"must be > 0, got {density}")
    sm = SHAPE_MODELS[model]
    ix, iy, iz = inertia_ratios(k1, k2)
    ok = realisable_k(k1, k2)
    # second moments per unit Ix: P = (I_j + I_k - I_i)/2
    p = np.stack([(iy + iz - ix) / 2, (ix + iz - iy) / 2, (ix + iy - iz) / 2])
    p = np.where(ok, p, np.nan)
    # d_i^2 = s * p_i / (m kappa_i) for the unknown scale s = Ix; volume fixes s.
    kappa = np.asarray(sm.kappa).reshape(3, *([1] * p[0].ndim))
    volume = np.asarray(mass, dtype=float) / np.asarray(density, dtype=float)
    with np.errstate(invalid="ignore"):
        root = np.sqrt(np.prod(p / (mass * kappa), axis=0))
        s = (volume / (sm.nu * root)) ** (2.0 / 3.0)
    return s * ix, s * iy, s * iz


def realisable_k(k1, k2):
    """True where (k1, k2) is inside the open realisable square |k1| < 1, |k2| < 1."""
    k1 = np.asarray(k1, dtype=float)
    k2 = np.asarray(k2, dtype=float)
    return (np.abs(k1) < 1.0) & (np.abs(k2) < 1.0)


def triangle_violations(inertia, label: str, rtol: float = 1e-12) -> list[str]:
    """Rigid-body triangle inequalities I_i <= I_j + I_k; one message per violated one.

    Equality (a flat lamina) is reported as ``borderline``; the relative tolerance
    ``rtol`` separates a real violation from round-off.
    """
    names = ("x", "y", "z")
    out = []
    vals = [float(v) for v in inertia]
    for i in range(3):
        j, k = [n for n in range(3) if n != i]
        lhs, rhs = vals[i], vals[j] + vals[k]
        scale = max(abs(lhs), abs(rhs), 1e-300)
        if lhs - rhs > rtol * scale:
            out.append(
                f"{label}: triangle inequality I{names[i]} <= I{names[j]} + I{names[k]} violated "
                f"({lhs:.6g} > {rhs:.6g})"
            )
        elif abs(lhs - rhs) <= rtol * scale:
            out.append(
                f"{label}: triangle inequality I{names[i]} <= I{names[j]} + I{names[k]} is "
                f"borderline (equality, {lhs:.6g} = {rhs:.6g}: a flat lamina)"
            )
    return out


EQ63_RTOL = 5e-3  # Eq 63 prints three significant digits: half a unit of the third


def eq63_check(mass: float = 20.0, density: float = 100.0) -> dict:
    """Does (k1, k2) = (0, -0.25) with the Eq 62 mass and density give Eq 63's inertias?

    For each homogeneous model: the inertias, their ratio to Eq 63, and the mass (at the
    given density) or density (at the given mass) that would reproduce Eq 63 (I scales as
    m^(5/3) rho^(-2/3) at fixed shape).
    """
    k1, k2 = EQ63_ANCHOR["k1"], EQ63_ANCHOR["k2"]
    paper = np.asarray(EQ63_ANCHOR["inertia"])
    out = {
        "paper": {"k1": k1, "k2": k2, "mass": mass, "density": density, "inertia": paper.tolist()},
        "models": [],
    }
    for model in SHAPE_MODELS:
        ii = np.array([float(v) for v in tip_inertia(k1, k2, mass, density, model)])
        factor = float(paper[0] / ii[0])
        out["models"].append(
            {
                "model": model,
                "inertia": ii.tolist(),
                "ratio_paper_over_model": factor,
                "ratios_consistent": bool(np.allclose(ii / ii[0], paper / paper[0], rtol=1e-3)),
                "reproduces_eq63": bool(np.allclose(ii, paper, rtol=EQ63_RTOL)),
                "mass_for_eq63_kg": mass * factor**0.6,
                "density_for_eq63_kg_m3": density * factor**-1.5,
            }
        )
    return out
