//! Geo-referencing (`vp4d::world::geo`) against published reference points
//! and independent oracles (the WGS84 definition, the length of a parallel,
//! a series for the meridian arc), round trips where drones fly, the heading
//! and bearing conventions, the error of the flat-Earth shortcut that the
//! exact method replaces, and the scenario file's `geo` block.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use glam::DVec3;
use vp4d::scenario::Format;
use vp4d::world::geo::{WGS84_A, WGS84_B, WGS84_E2, WGS84_F};
use vp4d::world::{GeoOrigin, Geodetic};
use vp4d::{ErrorKind, Scenario};

fn geodetic(latitude: f64, longitude: f64, altitude: f64) -> Geodetic {
    Geodetic { latitude, longitude, altitude }
}

fn origin(latitude: f64, longitude: f64, altitude: f64, heading: f64) -> GeoOrigin {
    GeoOrigin { latitude, longitude, altitude, heading }
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

/// The prime-vertical radius of curvature, from its definition.
fn n_radius(lat_deg: f64) -> f64 {
    let s = lat_deg.to_radians().sin();
    WGS84_A / (1.0 - WGS84_E2 * s * s).sqrt()
}

/// The meridian radius of curvature, from its definition.
fn m_radius(lat_deg: f64) -> f64 {
    let s = lat_deg.to_radians().sin();
    WGS84_A * (1.0 - WGS84_E2) / (1.0 - WGS84_E2 * s * s).powf(1.5)
}

/// Meridian arc length from the equator to `lat_deg`, by Helmert's series
/// in the third flattening n = f / (2 - f), to n^4 (truncation below
/// 1e-7 m): independent of vp4d's ECEF route.
fn meridian_arc(lat_deg: f64) -> f64 {
    let n = WGS84_F / (2.0 - WGS84_F);
    let (n2, n3, n4) = (n * n, n * n * n, n * n * n * n);
    let p = lat_deg.to_radians();
    WGS84_A / (1.0 + n)
        * ((1.0 + n2 / 4.0 + n4 / 64.0) * p - 1.5 * (n - n3 / 8.0) * (2.0 * p).sin()
            + 15.0 / 16.0 * (n2 - n4 / 4.0) * (4.0 * p).sin()
            - 35.0 / 48.0 * n3 * (6.0 * p).sin()
            + 315.0 / 512.0 * n4 * (8.0 * p).sin())
}

#[test]
fn wgs84_reference_points_in_ecef() {
    // The definition of the ellipsoid: the equator at the prime meridian is
    // a from the centre along +x, 90 degrees east along +y, the poles b
    // (6356752.314245...) along z.
    let cases = [
        (geodetic(0.0, 0.0, 0.0), DVec3::new(WGS84_A, 0.0, 0.0)),
        (geodetic(0.0, 90.0, 0.0), DVec3::new(0.0, WGS84_A, 0.0)),
        (geodetic(0.0, 180.0, 100.0), DVec3::new(-(WGS84_A + 100.0), 0.0, 0.0)),
        (geodetic(90.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 6_356_752.314_245)),
        (geodetic(-90.0, 0.0, 10.0), DVec3::new(0.0, 0.0, -6_356_762.314_245)),
    ];
    for (g, ecef) in cases {
        let got = g.to_ecef();
        assert!(close(got, ecef, 1e-6), "{g:?}: {got} != {ecef}");
        let back = Geodetic::from_ecef(ecef);
        assert!((back.latitude - g.latitude).abs() < 1e-12, "{g:?}: {back:?}");
        assert!((back.altitude - g.altitude).abs() < 1e-6, "{g:?}: {back:?}");
        if g.latitude.abs() < 90.0 {
            assert!((back.longitude - g.longitude).abs() < 1e-12, "{g:?}: {back:?}");
        }
    }
    assert!((WGS84_B - 6_356_752.314_245_18).abs() < 1e-6);
}

#[test]
fn octave_geodetic2ecef_worked_example() {
    // The Aalborg GPS Centre example of Octave's mapping package,
    // https://octave.sourceforge.io/mapping/function/geodetic2ecef.html:
    // lat 57.02929569, lon 9.950248114, h 56.95 m gives
    // X = 3426949.39675307, Y = 601195.852419885, Z = 5327723.99358255.
    let g = geodetic(57.029_295_69, 9.950_248_114, 56.95);
    let want = DVec3::new(3_426_949.396_753_07, 601_195.852_419_885, 5_327_723.993_582_55);
    let got = g.to_ecef();
    assert!(close(got, want, 1e-5), "{got} != {want}");
    let back = Geodetic::from_ecef(want);
    assert!((back.latitude - g.latitude).abs() < 1e-11, "{back:?}");
    assert!((back.longitude - g.longitude).abs() < 1e-11, "{back:?}");
    assert!((back.altitude - g.altitude).abs() < 1e-5, "{back:?}");
}

#[test]
fn matlab_geodetic2enu_matterhorn_from_zermatt() {
    // MATLAB Mapping Toolbox's geodetic2enu example,
    // https://de.mathworks.com/help/map/ref/geodetic2enu.html: the
    // Matterhorn (45.976, 7.658, 4531 m) seen from Zermatt (46.017, 7.750,
    // 1673 m) on WGS84 is east -7134.8, north -4556.3, up 2852.4 (shown to
    // 5 significant digits). Its inverse, enu2geodetic
    // (https://fr.mathworks.com/help/map/ref/enu2geodetic.html), gives the
    // Matterhorn back.
    let zermatt = origin(46.017, 7.750, 1673.0, 0.0);
    let local = zermatt.to_local(&geodetic(45.976, 7.658, 4531.0));
    assert!(close(local, DVec3::new(-7134.8, -4556.3, 2852.4), 0.05), "{local}");
    let g = zermatt.to_geodetic(DVec3::new(-7134.8, -4556.3, 2852.4));
    assert!((g.latitude - 45.976).abs() < 5e-4 && (g.longitude - 7.658).abs() < 5e-4, "{g:?}");
    assert!((g.altitude - 4531.0).abs() < 0.5, "{g:?}");
}

#[test]
fn octave_geodetic2enu_worked_example() {
    // Octave's mapping package, https://octave.sourceforge.io/mapping/function/geodetic2enu.html:
    // (42.002, -81.998, 1000 m) from (42, -82, 200 m) is
    // e = 165.72, n = 222.18, u = 799.99.
    let o = origin(42.0, -82.0, 200.0, 0.0);
    let local = o.to_local(&geodetic(42.002, -81.998, 1000.0));
    assert!(close(local, DVec3::new(165.72, 222.18, 799.99), 0.005), "{local}");
}

#[test]
fn a_degree_of_longitude_is_pi_over_180_n_cos_phi() {
    // Along a parallel the ground is a circle of radius N(phi) cos(phi):
    // one degree of it is an arc of pi/180 N cos(phi) metres, a chord of
    // 2 N cos(phi) sin(0.5 degree). Measured in a local frame at one end,
    // with any heading (the distance does not depend on it).
    for (k, phi) in [0.0, 30.0, 45.0, 60.0, -33.0, 80.0].into_iter().enumerate() {
        let o = origin(phi, 10.0, 0.0, 40.0 * k as f64);
        let radius = n_radius(phi) * phi.to_radians().cos();
        let chord = 2.0 * radius * 0.5_f64.to_radians().sin();
        let d = o.to_local(&geodetic(phi, 11.0, 0.0)).length();
        assert!((d - chord).abs() < 1e-6, "phi {phi}: {d} != {chord}");
        let arc = PI / 180.0 * radius;
        // The chord is short of the arc by arc^3 / (24 r^2): 1.4 m here.
        assert!((arc - d - arc.powi(3) / (24.0 * radius * radius)).abs() < 1e-3, "phi {phi}");
        // A hundredth of a degree: chord and arc agree to micrometres.
        let d = o.to_local(&geodetic(phi, 10.01, 0.0)).length();
        assert!((d - arc / 100.0).abs() < 1e-5, "phi {phi}: {d} != {}", arc / 100.0);
    }
}

#[test]
fn north_displacements_match_the_meridian_arc() {
    for phi in [0.0, 30.0, 45.0, 60.0, -33.0, -70.0] {
        let o = origin(phi, -3.0, 0.0, 0.0);
        // A ground point 0.01 degree north: the chord from the origin is the
        // meridian arc less arc^3 / (24 M^2) (1.4 micrometres).
        let arc = meridian_arc(phi + 0.01) - meridian_arc(phi);
        let d = o.to_local(&geodetic(phi + 0.01, -3.0, 0.0));
        assert!(d.x.abs() < 1e-9, "phi {phi}: {d}");
        assert!((d.length() - arc).abs() < 1e-5, "phi {phi}: {} != {arc}", d.length());
        // 1 km north on the local ground plane lands 1 km of meridian arc
        // north (the tangent is longer than its arc by micrometres), and
        // its height is the curvature, d^2 / 2M.
        let g = o.to_geodetic(DVec3::new(0.0, 1000.0, 0.0));
        assert!((g.longitude + 3.0).abs() < 1e-12, "phi {phi}: {g:?}");
        let along = meridian_arc(g.latitude) - meridian_arc(phi);
        assert!((along - 1000.0).abs() < 1e-4, "phi {phi}: {along}");
        let drop = 1000.0_f64.powi(2) / (2.0 * m_radius(phi));
        assert!((g.altitude - drop).abs() < 1e-4, "phi {phi}: {} != {drop}", g.altitude);
    }
}

#[test]
fn local_round_trips_out_to_20_km_and_500_m() {
    let mut worst: f64 = 0.0;
    for (lat, lon) in
        [(0.0, 0.0), (12.0, -70.0), (46.0, 7.7), (60.0, 25.0), (-33.0, 151.0), (-70.0, -60.0), (89.5, 179.9)]
    {
        for heading in [0.0, 37.0, 90.0, 180.0, 271.5, -20.0] {
            let o = origin(lat, lon, 321.0, heading);
            for r in [0.0, 1.0, 150.0, 1_000.0, 5_000.0, 20_000.0] {
                for k in 0..8 {
                    let a = k as f64 * PI / 4.0 + 0.3;
                    for z in [0.0, 2.5, 120.0, 500.0] {
                        let p = DVec3::new(r * a.cos(), r * a.sin(), z);
                        let g = o.to_geodetic(p);
                        assert!((-90.0..=90.0).contains(&g.latitude) && (-180.0..=180.0).contains(&g.longitude));
                        let back = o.to_local(&g);
                        worst = worst.max((back - p).length());
                        assert!((back - p).length() < 1e-6, "{o:?} {p}: {back}");
                    }
                }
            }
        }
    }
    // The method is exact: what is left is double rounding on ECEF values.
    assert!(worst < 1e-7, "{worst}");
}

#[test]
fn heading_turns_the_local_axes() {
    let (lat, lon) = (51.5, -0.12);
    let enu = origin(lat, lon, 40.0, 0.0);
    let same = |a: Geodetic, b: Geodetic| {
        (a.latitude - b.latitude).abs() < 1e-12
            && (a.longitude - b.longitude).abs() < 1e-12
            && (a.altitude - b.altitude).abs() < 1e-9
    };
    // Heading 0: x = east, y = north, z = up; the origin itself is the
    // origin's point.
    assert!(same(enu.to_geodetic(DVec3::ZERO), geodetic(lat, lon, 40.0)));
    let g = enu.to_geodetic(DVec3::new(0.0, 100.0, 0.0));
    assert!(g.latitude > lat && (g.longitude - lon).abs() < 1e-12, "{g:?}");
    let g = enu.to_geodetic(DVec3::new(100.0, 0.0, 0.0));
    assert!(g.longitude > lon, "{g:?}");
    // Heading 90: local +y points east, +x south.
    let turned = origin(lat, lon, 40.0, 90.0);
    assert!(same(turned.to_geodetic(DVec3::new(0.0, 100.0, 7.0)), enu.to_geodetic(DVec3::new(100.0, 0.0, 7.0))));
    assert!(same(turned.to_geodetic(DVec3::new(100.0, 0.0, 0.0)), enu.to_geodetic(DVec3::new(0.0, -100.0, 0.0))));
    // Any heading: east = x cos h + y sin h, north = -x sin h + y cos h.
    for h in [30.0, 135.0, -60.0, 400.0] {
        let o = origin(lat, lon, 40.0, h);
        let (s, c) = f64::to_radians(h).sin_cos();
        let (x, y) = (70.0, -25.0);
        let want = enu.to_geodetic(DVec3::new(x * c + y * s, -x * s + y * c, 3.0));
        assert!(same(o.to_geodetic(DVec3::new(x, y, 3.0)), want), "heading {h}");
    }
}

#[test]
fn bearing_of_yaw_is_compass_degrees() {
    let enu = origin(10.0, 20.0, 0.0, 0.0);
    for (yaw, bearing) in [(0.0, 90.0), (FRAC_PI_2, 0.0), (PI, 270.0), (-FRAC_PI_2, 180.0), (PI / 4.0, 45.0)] {
        assert!((enu.bearing_of_yaw(yaw) - bearing).abs() < 1e-12, "yaw {yaw}: {}", enu.bearing_of_yaw(yaw));
    }
    let turned = origin(10.0, 20.0, 0.0, 90.0);
    assert!((turned.bearing_of_yaw(FRAC_PI_2) - 90.0).abs() < 1e-12, "+y points east");
    assert!((turned.bearing_of_yaw(0.0) - 180.0).abs() < 1e-12, "+x points south");
    // Unwrapped yaws and headings wrap into [0, 360), never onto 360.
    assert!((enu.bearing_of_yaw(4.0 * PI + FRAC_PI_2)).abs() < 1e-9);
    assert!((origin(0.0, 0.0, 0.0, -725.0).bearing_of_yaw(0.0) - 85.0).abs() < 1e-9);
    for k in -50..50 {
        let b = origin(0.0, 0.0, 0.0, 17.0 * k as f64).bearing_of_yaw(0.3 * k as f64);
        assert!((0.0..360.0).contains(&b), "{b}");
    }
    let b = enu.bearing_of_yaw(FRAC_PI_2 + 1e-17);
    assert!((0.0..360.0).contains(&b), "{b}");
    // Measured: a step along the yaw, seen as east and north at the origin,
    // has that compass bearing.
    for heading in [0.0, 25.0, 200.0] {
        let o = origin(-33.0, 151.0, 10.0, heading);
        for yaw in [0.0_f64, 1.0, 2.5, -2.0, 7.0] {
            let step = 1000.0 * DVec3::new(yaw.cos(), yaw.sin(), 0.0);
            let d = origin(-33.0, 151.0, 10.0, 0.0).to_local(&o.to_geodetic(step));
            let measured = d.x.atan2(d.y).to_degrees().rem_euclid(360.0);
            let diff = (o.bearing_of_yaw(yaw) - measured + 180.0).rem_euclid(360.0) - 180.0;
            assert!(diff.abs() < 1e-9, "heading {heading} yaw {yaw}: {diff}");
        }
    }
}

#[test]
fn the_flat_tangent_plane_shortcut_is_centimetres_off_at_1_km() {
    // lat = lat0 + north / M, lon = lon0 + east / (N cos lat0),
    // alt = alt0 + up, measured against the exact conversion.
    let flat = |o: &GeoOrigin, east: f64, north: f64, up: f64| {
        let lat = o.latitude + (north / m_radius(o.latitude)).to_degrees();
        let lon = o.longitude + (east / (n_radius(o.latitude) * o.latitude.to_radians().cos())).to_degrees();
        geodetic(lat, lon, o.altitude + up)
    };
    let mut report = Vec::new();
    for (lat, horizontal_east) in [(0.0, 0.0), (30.0, 0.045), (45.0, 0.078), (60.0, 0.135)] {
        let o = origin(lat, 5.0, 0.0, 0.0);
        for (east, north) in [(1000.0, 0.0), (0.0, 1000.0), (707.1068, 707.1068)] {
            let wanted = DVec3::new(east, north, 0.0);
            let err = o.to_local(&flat(&o, east, north, 0.0)) - wanted;
            let (horizontal, vertical) = (err.x.hypot(err.y), -err.z);
            report
                .push(format!("lat {lat} e {east} n {north}: horizontal {horizontal:.5} m, vertical {vertical:.5} m"));
            println!("flat shortcut, {}", report.last().unwrap());
            // Vertically: the ground plane rises above the ellipsoid by
            // d^2 / 2R, which the shortcut drops: 7.8 cm at 1 km.
            assert!((0.077..0.080).contains(&vertical), "{}", report.last().unwrap());
            // Horizontally: a straight line east leaves the parallel, which
            // curves towards the pole, by d^2 tan(lat) / 2N; north is
            // right to a millimetre.
            if north == 0.0 {
                assert!((horizontal - horizontal_east).abs() < 0.002, "{}", report.last().unwrap());
            } else if east == 0.0 {
                assert!(horizontal < 0.002, "{}", report.last().unwrap());
            }
        }
    }
    // As written, with the radii at the ellipsoid, it also shrinks
    // horizontal distances by R / (R + alt0): 7.8 cm more at 1 km for an
    // origin 500 m up.
    let high = origin(0.0, 5.0, 500.0, 0.0);
    let err = high.to_local(&flat(&high, 1000.0, 0.0, 0.0)) - DVec3::new(1000.0, 0.0, 0.0);
    assert!((err.x - 1000.0 * 500.0 / WGS84_A).abs() < 0.001, "{err}");
    // At 10 km the vertical error is a hundred times larger.
    let o = origin(45.0, 5.0, 0.0, 0.0);
    let err = o.to_local(&flat(&o, 0.0, 10_000.0, 0.0));
    assert!((-err.z - 7.85).abs() < 0.05, "{err}");
}

#[test]
fn validate_checks_every_field_and_names_it() {
    assert!(origin(-90.0, 180.0, -50.0, 720.0).validate().is_ok());
    for (g, field, value) in [
        (origin(90.5, 0.0, 0.0, 0.0), "geo.latitude", "90.5"),
        (origin(f64::NAN, 0.0, 0.0, 0.0), "geo.latitude", "NaN"),
        (origin(0.0, -180.1, 0.0, 0.0), "geo.longitude", "-180.1"),
        (origin(0.0, 0.0, f64::INFINITY, 0.0), "geo.altitude", "inf"),
        (origin(0.0, 0.0, 0.0, f64::NAN), "geo.heading", "NaN"),
    ] {
        let e = g.validate().unwrap_err();
        assert_eq!((e.kind(), e.field(), e.value()), (ErrorKind::Invalid, field, Some(value)), "{e}");
    }
}

// The scenario file's `geo` block.

const SCENARIO: &str = "\
format: vp4d-scenario
version: 1
name: geo
time: {horizon: 2, step: 1.0}
height_map: {cell_size: 1.0, heights: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]}
actors:
  - shape: {type: box, length: 0.5, width: 0.5, height: 1.8}
    trajectory: [[0.5, 0.5, 0.0], [0.5, 1.5, 0.0]]
drones:
  - start: [2.5, 2.5, 3.0, 0.0]
    camera: {focal_px: 500, width: 640, height: 480, tilt: 1.4}
    limits: {max_speed: 1.0, max_yaw_rate: 1.0}
";

fn load(geo: &str) -> vp4d::Result<Scenario> {
    Scenario::from_text(&format!("{SCENARIO}{geo}"), Format::Yaml, std::path::Path::new("."))
}

#[test]
fn scenario_geo_loads_and_round_trips_in_every_format() {
    let s = load("geo: {latitude: -33.8568, longitude: 151.2153, altitude: 25.5, heading: 30}\n").unwrap();
    assert_eq!(s.geo, Some(origin(-33.8568, 151.2153, 25.5, 30.0)));
    let dir = tempfile::tempdir().unwrap();
    for format in [Format::Yaml, Format::Json, Format::Toml] {
        let text = s.to_native(format).unwrap();
        assert!(text.contains("151.2153"), "{text}");
        let back = Scenario::from_text(&text, format, dir.path()).unwrap();
        assert_eq!(back, s, "{}", format.name());
    }
    // Through a file, as `vp4d convert` writes it.
    let out = dir.path().join("geo.yaml");
    s.save_native(&out).unwrap();
    assert_eq!(Scenario::load(&out).unwrap(), s);
}

#[test]
fn scenario_geo_altitude_and_heading_default_to_zero() {
    let s = load("geo: {latitude: 46.0, longitude: 7.75}\n").unwrap();
    assert_eq!(s.geo, Some(origin(46.0, 7.75, 0.0, 0.0)));
    assert_eq!(load("").unwrap().geo, None);
    // Latitude and longitude are required, and nothing else is accepted.
    for bad in ["geo: {longitude: 7.75}\n", "geo: {latitude: 46.0}\n", "geo: {latitude: 46, longitude: 7, north: 1}\n"]
    {
        let e = load(bad).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parse, "{bad}: {e}");
        assert!(e.field().starts_with("geo"), "{bad}: {e}");
    }
}

#[test]
fn scenario_bad_geo_is_named() {
    let e = load("geo: {latitude: 91, longitude: 7.75}\n").unwrap_err();
    assert_eq!(e.to_string(), "geo.latitude = 91: must be within [-90, 90]");
    let e = load("geo: {latitude: 46, longitude: 200}\n").unwrap_err();
    assert_eq!((e.field(), e.value()), ("geo.longitude", Some("200")));
    let e = load("geo: {latitude: 46, longitude: 7, altitude: 1.0e9}\n").unwrap_err();
    assert_eq!(e.field(), "geo.altitude");
}

#[test]
fn imported_files_have_no_geo() {
    if !common::have_corpus() {
        return;
    }
    let gp = Scenario::load(common::corpus_dir().join("split/seq.yaml")).unwrap();
    assert_eq!(gp.geo, None);
    let scene = Scenario::load(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/street.glb")).unwrap();
    assert_eq!(scene.geo, None);
}

#[test]
fn scene_scenarios_keep_their_geo() {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes"));
    let text = "format: vp4d-scenario\nversion: 1\nset: {file: street.glb}\ngeo: {latitude: 48.8584, longitude: 2.2945, altitude: 35}\n";
    let s = Scenario::from_text(text, Format::Yaml, dir).unwrap();
    assert_eq!(s.geo, Some(origin(48.8584, 2.2945, 35.0, 0.0)));
    let back =
        Scenario::from_text(&s.to_native(Format::Yaml).unwrap(), Format::Yaml, std::path::Path::new(".")).unwrap();
    assert_eq!(back.geo, s.geo);
}
