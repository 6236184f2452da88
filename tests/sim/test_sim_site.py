"""The geomagnetic field and Earth rotation at the twin's calibration site."""

import datetime as dt

import numpy as np
import ppigrf
import pytest

from limbkit.sim.site import DEFAULT_SITE, EARTH_ROTATION_RATE_RAD_S, Site, site_field


def _ppigrf_components(site):
    when = dt.datetime(site.date.year, site.date.month, site.date.day)
    east, north, up = ppigrf.igrf(site.longitude_deg, site.latitude_deg, site.height_m / 1000.0, when)
    return float(np.ravel(east)[0]), float(np.ravel(north)[0]), float(np.ravel(up)[0])


def test_default_site_is_canterbury_on_2015_07_01():
    assert (DEFAULT_SITE.latitude_deg, DEFAULT_SITE.longitude_deg, DEFAULT_SITE.height_m) == (51.2665, 1.0889, 20.0)
    assert DEFAULT_SITE.date == dt.date(2015, 7, 1)


def test_magnitude_and_inclination_equal_ppigrf():
    east, north, up = _ppigrf_components(DEFAULT_SITE)
    field = site_field()
    total_ut = np.sqrt(east**2 + north**2 + up**2) / 1000.0
    inclination = np.arctan(-up / np.hypot(east, north))
    assert field.magnitude_ut == pytest.approx(total_ut, rel=1e-12)
    assert field.inclination_rad == pytest.approx(inclination, rel=1e-12)
    assert field.declination_rad == pytest.approx(np.arctan2(east, north), rel=1e-12)
    assert np.linalg.norm(field.field_nwu_ut) == pytest.approx(total_ut, rel=1e-12)


def test_field_is_in_magnetic_north_west_up_with_the_expected_dip():
    field = site_field()
    b = field.field_nwu_ut
    # x is magnetic north by definition: no west component, horizontal part positive, dipping down in the UK.
    assert b[1] == 0.0 and b[0] > 0 and b[2] < 0
    assert 66.0 < np.degrees(field.inclination_rad) < 67.0
    assert 48.0 < field.magnitude_ut < 49.0
    assert np.degrees(np.arctan2(-b[2], b[0])) == pytest.approx(np.degrees(field.inclination_rad), abs=1e-12)


def test_earth_rate_has_the_sidereal_magnitude_and_the_latitude_elevation():
    field = site_field()
    rate = field.earth_rate_nwu_rad_s()
    assert np.linalg.norm(rate) == pytest.approx(EARTH_ROTATION_RATE_RAD_S, rel=1e-12)
    assert np.degrees(np.arcsin(rate[2] / np.linalg.norm(rate))) == pytest.approx(DEFAULT_SITE.latitude_deg)


def test_another_site_gives_another_field():
    south = Site("Cape Town", -33.92, 18.42, 0.0, dt.date(2015, 7, 1))
    field = site_field(south)
    assert field.field_nwu_ut[2] > 0  # southern hemisphere: the field points up
    assert field.inclination_rad < 0
