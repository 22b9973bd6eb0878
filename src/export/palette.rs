//! The colours of drones and actors, one palette for every output that
//! draws them: the CLI's pictures (top-down plan, views grid, reward plot)
//! and the KML paths, so that a drone has the same colour in all of them.
//! Actors are warm, drones cool, so the two never read as one another.

/// An RGB colour, 8 bits a channel.
pub type Rgb = [u8; 3];

/// Actors' colours, in order; actor `a` takes `a % 6`.
pub const ACTOR_COLOURS: [Rgb; 6] =
    [[230, 120, 20], [200, 40, 60], [170, 110, 0], [220, 60, 160], [140, 70, 30], [250, 170, 40]];

/// Drones' colours, in order; drone `d` takes `d % 6`.
pub const DRONE_COLOURS: [Rgb; 6] =
    [[30, 90, 220], [0, 150, 140], [110, 60, 200], [20, 140, 40], [0, 110, 170], [90, 120, 40]];

/// Actor `a`'s colour.
pub fn actor_colour(a: usize) -> Rgb {
    ACTOR_COLOURS[a % ACTOR_COLOURS.len()]
}

/// Drone `d`'s colour.
pub fn drone_colour(d: usize) -> Rgb {
    DRONE_COLOURS[d % DRONE_COLOURS.len()]
}

/// The colour of hue `h`, saturation `s` and lightness `l` (each in
/// [0, 1]), for colourings with as many entries as their data has (face
/// ids, image groups).
pub fn hsl(h: f64, s: f64, l: f64) -> Rgb {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let x = c * (1.0 - ((h * 6.0) % 2.0 - 1.0).abs());
    let (r, g, b) = match (h * 6.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    [r, g, b].map(|v| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_palettes_are_distinct_within_and_between() {
        for (i, c) in DRONE_COLOURS.iter().chain(&ACTOR_COLOURS).enumerate() {
            let all: Vec<&Rgb> = DRONE_COLOURS.iter().chain(&ACTOR_COLOURS).collect();
            assert!(all[..i].iter().all(|o| *o != c), "{c:?} repeats");
        }
        assert_eq!(drone_colour(7), DRONE_COLOURS[1]);
    }

    #[test]
    fn hsl_gives_the_primaries() {
        assert_eq!(hsl(0.0, 1.0, 0.5), [255, 0, 0]);
        assert_eq!(hsl(1.0 / 3.0, 1.0, 0.5), [0, 255, 0]);
        assert_eq!(hsl(2.0 / 3.0, 1.0, 0.5), [0, 0, 255]);
        assert_eq!(hsl(0.3, 0.0, 0.5), [128, 128, 128]);
    }
}
