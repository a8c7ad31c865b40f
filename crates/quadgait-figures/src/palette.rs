//! The gait colours, defined once for every figure and sweep plot drawn here and for the
//! Python package's `quadgait.plot` (which reads them from the extension as hex strings).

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
}
