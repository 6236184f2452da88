"""The Earth's magnetic field and rotation at the calibration site of the simulated bench experiments.

The paper says only that the experiments took place in "a UK Hospital"; its authors are from the University of
Kent and East Kent Hospitals, so the twin places its bench at the Kent and Canterbury Hospital, Canterbury, UK,
on 2015-07-01. Both are plain constants (:data:`DEFAULT_SITE`) that a user changes to model another bench.

The field comes from the International Geomagnetic Reference Field (IGRF, via ``ppigrf``). limbkit's global frame
is North-West-Up with x along *magnetic* north (the horizontal component of the field), so the declination is
removed: in that frame the field is ``(H, 0, -Z)`` with ``H`` the horizontal intensity and ``Z`` the downward
(vertical) component, which in the northern hemisphere points down (negative z).
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

import numpy as np

EARTH_ROTATION_RATE_RAD_S = 7.292115e-5
"""Sidereal rotation rate of the Earth (WGS-84 value), rad/s."""


@dataclass(frozen=True)
class Site:
    """Where and when the bench experiments happen.

    Attributes
    ----------
    name : str
        Human-readable place name.
    latitude_deg, longitude_deg : float
        Geodetic latitude (north positive) and longitude (east positive), degrees.
    height_m : float
        Height above the WGS-84 ellipsoid, metres.
    date : datetime.date
        Date at which the IGRF coefficients are evaluated.
    """

    name: str
    latitude_deg: float
    longitude_deg: float
    height_m: float
    date: _dt.date


DEFAULT_SITE = Site(
    name="Kent and Canterbury Hospital, Canterbury, UK",
    latitude_deg=51.2665,
    longitude_deg=1.0889,
    height_m=20.0,
    date=_dt.date(2015, 7, 1),
)
"""The twin's calibration site and date (the paper names only "a UK Hospital")."""


@dataclass(frozen=True)
class SiteField:
    """The geomagnetic field at a site, expressed in limbkit's magnetic NWU frame.

    Attributes
    ----------
    field_nwu_ut : numpy.ndarray
        (3,) field vector in uT: ``(horizontal intensity, 0, up component)``; the up component is negative where
        the field dips downwards (northern hemisphere).
    magnitude_ut : float
        Total intensity |B| in uT.
    horizontal_ut : float
        Horizontal intensity H in uT.
    inclination_rad : float
        Dip angle, positive when the field points below the horizon: ``atan2(Z_down, H)``.
    declination_rad : float
        Angle from geographic (true) north to magnetic north, positive towards east.
    site : Site
        Where and when the field was evaluated.
    model : str
        The field model used.
    """

    field_nwu_ut: np.ndarray
    magnitude_ut: float
    horizontal_ut: float
    inclination_rad: float
    declination_rad: float
    site: Site
    model: str

    def earth_rate_nwu_rad_s(self) -> np.ndarray:
        """The Earth's rotation vector in the magnetic NWU frame (rad/s).

        In a true-north NWU frame it is ``Omega * (cos(lat), 0, sin(lat))``. Magnetic north lies ``declination``
        east of true north, so true north sits at ``+declination`` about z (towards west) from the x axis.
        """
        lat = np.radians(self.site.latitude_deg)
        d = self.declination_rad
        horizontal = EARTH_ROTATION_RATE_RAD_S * np.cos(lat)
        return np.array([horizontal * np.cos(d), horizontal * np.sin(d), EARTH_ROTATION_RATE_RAD_S * np.sin(lat)])

    def as_dict(self) -> dict:
        """JSON-ready summary (for sidecars)."""
        return {
            "site": self.site.name,
            "latitude_deg": self.site.latitude_deg,
            "longitude_deg": self.site.longitude_deg,
            "height_m": self.site.height_m,
            "date": self.site.date.isoformat(),
            "model": self.model,
            "field_nwu_uT": [float(v) for v in self.field_nwu_ut],
            "magnitude_uT": self.magnitude_ut,
            "inclination_deg": float(np.degrees(self.inclination_rad)),
            "declination_deg": float(np.degrees(self.declination_rad)),
            "earth_rate_nwu_rad_s": [float(v) for v in self.earth_rate_nwu_rad_s()],
        }


def igrf_east_north_up_nt(site: Site = DEFAULT_SITE) -> tuple[float, float, float]:
    """IGRF field components (east, north, up) in nT at ``site`` (geodetic), straight from ``ppigrf``."""
    import ppigrf  # a peer library that reads its coefficient tables on import: loaded only when a field is computed

    when = _dt.datetime(site.date.year, site.date.month, site.date.day)
    east, north, up = ppigrf.igrf(site.longitude_deg, site.latitude_deg, site.height_m / 1000.0, when)
    return float(np.ravel(east)[0]), float(np.ravel(north)[0]), float(np.ravel(up)[0])


def site_field(site: Site = DEFAULT_SITE) -> SiteField:
    """The Earth's field at ``site`` in the magnetic NWU frame (declination removed).

    Parameters
    ----------
    site : Site
        Location and date; :data:`DEFAULT_SITE` by default.

    Returns
    -------
    SiteField
        For the default site |B| is about 48.7 uT with an inclination of about 66.3 deg.
    """
    east_nt, north_nt, up_nt = igrf_east_north_up_nt(site)
    horizontal_nt = float(np.hypot(east_nt, north_nt))
    field = np.array([horizontal_nt, 0.0, up_nt]) / 1000.0
    return SiteField(
        field_nwu_ut=field,
        magnitude_ut=float(np.linalg.norm(field)),
        horizontal_ut=horizontal_nt / 1000.0,
        inclination_rad=float(np.arctan2(-up_nt, horizontal_nt)),
        declination_rad=float(np.arctan2(east_nt, north_nt)),
        site=site,
        model="IGRF (ppigrf)",
    )
