"""Physical parameters of the rotating cantilever beam (paper, Section 4)."""

from __future__ import annotations

import warnings
from dataclasses import InitVar, dataclass

from models._checks import require_finite, require_int, require_magnitude

_UNITS = {"length": "m", "density": "kg/m^3", "area": "m^2", "youngs_modulus": "N/m^2",
          "second_moment": "m^4", "hub_radius": "m", "tip_mass": "kg"}


@dataclass(frozen=True, kw_only=True)
class BeamParameters:
    """Uniform Euler-Bernoulli beam clamped to a rigid hub, SI units.

    Defaults are the paper's values (Section 4); the hub mass and inertia are not
    parameters because the hub motion is prescribed (errata 6). Every value lies in
    [1e-30, 1e30] in SI units (``hub_radius`` and ``tip_mass`` may also be 0): beyond, the
    models' scales (EI / (rho A L^4), rate^2 ...) leave double precision. How finely a model
    resolves the beam (segments n, ANCF elements, time step) is no physical parameter: it is
    an option of ``models.simulate``.

    Parameters
    ----------
    length : float
        Beam length L, m (> 0).
    density : float
        Mass density rho, kg/m^3 (> 0).
    area : float
        Cross-section area A, m^2 (> 0).
    youngs_modulus : float
        Young's modulus E, N/m^2 (> 0).
    second_moment : float
        Second moment of area I_z, m^4 (> 0).
    hub_radius : float
        Hub radius r (R in eqs. 2, 5, 7), m (>= 0).
    tip_mass : float
        Point mass m_T at the free end B, kg (>= 0).
    poisson_ratio : float
        Poisson's ratio nu, -1 < nu <= 0.5; sets the shear modulus G = E / (2 (1 + nu)) of the
        models with shear (``beam2d``), default 0.33 (aluminium, the paper's material).
    shear_coefficient : float
        Timoshenko's shear coefficient kappa, 0 < kappa <= 1, default 5/6 (a rectangle). The
        Euler-Bernoulli models (all but ``beam2d``) use neither; on the paper's slender beam
        (L / sqrt(I / A) = 750) shear changes the first frequency by a few 1e-6.
    segments, elements : int, optional
        Deprecated (removed without notice in a98f901; kept for one release with a
        FutureWarning): the discretisation is an option of ``models.simulate``. A beam built
        with them carries the value, and ``simulate`` uses it where its own option of that name
        is not given and the model takes it (``legacy_options``); ``dataclasses.replace`` drops it.
    """

    length: float = 8.0
    density: float = 2.7667e3
    area: float = 7.2968e-5
    youngs_modulus: float = 6.8952e10
    second_moment: float = 8.2189e-9
    hub_radius: float = 0.5
    tip_mass: float = 0.0
    poisson_ratio: float = 0.33
    shear_coefficient: float = 5.0 / 6.0
    segments: InitVar[int | None] = None
    elements: InitVar[int | None] = None

    def __post_init__(self, segments: int | None, elements: int | None) -> None:
        name = type(self).__name__
        legacy = {}
        for option, value in (("segments", segments), ("elements", elements)):
            if value is not None:
                legacy[option] = require_int(name, option, value, low=1)
                warnings.warn(
                    f"{name}({option}={value!r}) is deprecated and will be removed in the next release: pass "
                    f"{option}={value!r} to models.simulate instead; until then simulate uses the beam's "
                    f"{option} where its own {option} option is not given", FutureWarning, stacklevel=3)
        # not a field: equality, hashing and asdict (the store's key) see the physics only
        object.__setattr__(self, "_legacy_options", legacy)
        for field in ("length", "density", "area", "youngs_modulus", "second_moment", "hub_radius", "tip_mass"):
            zero = field in ("hub_radius", "tip_mass")
            value = require_magnitude(name, field, getattr(self, field), _UNITS[field], zero=zero)
            object.__setattr__(self, field, value)
        nu = require_finite(name, "poisson_ratio", self.poisson_ratio)
        if not -1.0 < nu <= 0.5:
            raise ValueError(f"{name}.poisson_ratio = {nu!r}: must be in (-1, 0.5]")
        kappa = require_finite(name, "shear_coefficient", self.shear_coefficient)
        if not 0.0 < kappa <= 1.0:
            raise ValueError(f"{name}.shear_coefficient = {kappa!r}: must be in (0, 1]")
        object.__setattr__(self, "poisson_ratio", nu)
        object.__setattr__(self, "shear_coefficient", kappa)

    @property
    def mass_per_length(self) -> float:
        """rho A, kg/m."""
        return self.density * self.area

    @property
    def bending_stiffness(self) -> float:
        """E I_z, N m^2."""
        return self.youngs_modulus * self.second_moment

    @property
    def axial_stiffness(self) -> float:
        """E A, N."""
        return self.youngs_modulus * self.area

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)), N/m^2."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def shear_stiffness(self) -> float:
        """kappa G A, N."""
        return self.shear_coefficient * self.shear_modulus * self.area

    @property
    def rotary_inertia(self) -> float:
        """rho I_z, kg m (rotary inertia per length)."""
        return self.density * self.second_moment

    @property
    def legacy_options(self) -> dict[str, int]:
        """The deprecated ``segments`` and ``elements`` this beam was built with (option -> value)."""
        return dict(self._legacy_options)

    @property
    def slenderness(self) -> float:
        """Deprecated (removed without notice in 84c4667): L / sqrt(I_z / A), with a FutureWarning."""
        warnings.warn("BeamParameters.slenderness is deprecated and will be removed in the next release: use "
                      "beam.length / math.sqrt(beam.second_moment / beam.area)", FutureWarning, stacklevel=2)
        return self.length / (self.second_moment / self.area) ** 0.5

    @property
    def beam_mass(self) -> float:
        """rho A L, kg (without the tip mass)."""
        return self.mass_per_length * self.length
