//! The colours, defined once for every figure and sweep plot drawn here and for the Python
//! package's `quadgait.plot` (which reads them from the extension as hex strings): one
//! colour per gait, one per leg, and one per grid point of a sweep's gait map.

/// An sRGB colour: red, green, blue, 0 to 255 each.
pub type Rgb = [u8; 3];

/// Colours of the gaits by ladder index, cycling: walk blue, trot green, gallop red, then
/// purple, amber and teal for longer ladders.
pub const GAIT_COLORS: [Rgb; 6] = [
    [31, 100, 180],
    [30, 150, 50],
    [210, 40, 40],
    [150, 80, 170],
    [200, 130, 0],
    [0, 150, 150],
];

/// Colour of ladder gait `i`: [`GAIT_COLORS`], cycling.
pub fn gait_color(i: usize) -> Rgb {
    GAIT_COLORS[i % GAIT_COLORS.len()]
}

/// Colours of the grid points of a sweep's gait map, cycling (matplotlib's "tab10"). Not
/// gait colours: each point's line runs through every gait.
pub const POINT_COLORS: [Rgb; 10] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
    [255, 127, 14],
    [23, 190, 207],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
];

/// Colour of what lies outside the model's validity in a sweep's plots (a gait-map point
/// that fell, slipped or needed more friction than the threshold; the marker legend of
/// energy against speed): a light grey, lighter than tab10's grey point colour.
pub const INVALID_COLOR: Rgb = [185, 185, 185];

/// Colour of grid point `k` of a gait map: [`POINT_COLORS`], cycling.
pub fn point_color(k: usize) -> Rgb {
    POINT_COLORS[k % POINT_COLORS.len()]
}

/// Colours of the legs LF, RF, LH, RH (left legs drawn solid, right legs dashed): near
/// black, orange, magenta and sky blue, none of them a colour of walk, trot or gallop
/// (legs are drawn over the gait bands; the earlier red, blue, green and purple read as
/// gallop, walk, trot and the fourth gait).
pub const LEG_COLORS: [Rgb; 4] = [[25, 25, 25], [235, 140, 0], [190, 60, 170], [0, 170, 210]];

/// Colour of the gait switches (lines and markers) in every figure and in the animation:
/// a neutral dark grey, neither a gait's colour (red read as "gallop") nor a leg's.
pub const SWITCH_COLOR: Rgb = [100, 100, 100];

/// Whether leg `i` (LF, RF, LH, RH) is drawn dashed: the right legs.
pub fn leg_dashed(i: usize) -> bool {
    i == 1 || i == 3
}

/// The colour as `#rrggbb`, lower case (the notation of SVG, CSS and matplotlib).
pub fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_writes_two_lower_case_digits_per_channel() {
        assert_eq!(hex([31, 100, 180]), "#1f64b4");
        assert_eq!(hex([0, 150, 150]), "#009696");
        assert_eq!(hex([255, 0, 10]), "#ff000a");
    }

    #[test]
    fn gait_colors_cycle_walk_blue_trot_green_gallop_red() {
        assert_eq!(gait_color(0), [31, 100, 180]);
        assert_eq!(gait_color(1), [30, 150, 50]);
        assert_eq!(gait_color(2), [210, 40, 40]);
        assert_eq!(gait_color(6), gait_color(0));
        assert_eq!(gait_color(13), gait_color(1));
    }

    /// Distance in RGB space (0 to 441).
    fn distance(a: Rgb, b: Rgb) -> f64 {
        (0..3)
            .map(|k| (a[k] as f64 - b[k] as f64).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    #[test]
    fn leg_and_switch_colours_are_no_gait_colour() {
        // Legs and switches are drawn over the bands of walk, trot and gallop: each leg at
        // least 80 apart from those three (the closest pair is 82: RH's sky blue against
        // walk's blue, the one told apart by lightness), from the switches and from the
        // other legs (at least 150).
        for (i, &leg) in LEG_COLORS.iter().enumerate() {
            for &gait in &GAIT_COLORS[..3] {
                assert!(
                    distance(leg, gait) >= 80.0,
                    "leg {i} {leg:?} vs gait {gait:?}"
                );
            }
            assert!(distance(leg, SWITCH_COLOR) >= 80.0, "leg {i}");
            for &other in &LEG_COLORS[i + 1..] {
                assert!(
                    distance(leg, other) >= 150.0,
                    "leg {i} {leg:?} vs {other:?}"
                );
            }
        }
        // The switch colour is a grey (no hue to mistake for a gait).
        assert!(SWITCH_COLOR[0] == SWITCH_COLOR[1] && SWITCH_COLOR[1] == SWITCH_COLOR[2]);
        for &gait in &GAIT_COLORS {
            assert!(distance(SWITCH_COLOR, gait) >= 80.0, "{gait:?}");
        }
    }

    #[test]
    fn point_colors_are_tab10_and_cycle() {
        // matplotlib's tab10, as hex.
        let tab10 = [
            "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
            "#7f7f7f", "#bcbd22",
        ];
        let ours: Vec<String> = POINT_COLORS.iter().map(|c| hex(*c)).collect();
        assert_eq!(ours, tab10);
        assert_eq!(point_color(10), point_color(0));
    }
}
