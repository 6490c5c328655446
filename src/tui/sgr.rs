//! Select Graphic Rendition, the escape codes that set a terminal's colours
//! and attributes (`ESC[…m`): written once, for the live backend and for
//! the ANSI screenshots.

use ratatui::style::{Color, Modifier};
use std::fmt::Write;

/// Index in the 16-colour palette of a named colour (`None` for `Reset`,
/// indexed and RGB colours): the SGR codes and xterm's palette both count
/// them so.
pub fn named(c: Color) -> Option<u8> {
    Some(match c {
        Color::Black => 0,
        Color::Red => 1,
        Color::Green => 2,
        Color::Yellow => 3,
        Color::Blue => 4,
        Color::Magenta => 5,
        Color::Cyan => 6,
        Color::Gray => 7,
        Color::DarkGray => 8,
        Color::LightRed => 9,
        Color::LightGreen => 10,
        Color::LightYellow => 11,
        Color::LightBlue => 12,
        Color::LightMagenta => 13,
        Color::LightCyan => 14,
        Color::White => 15,
        _ => return None,
    })
}

/// Appends the SGR parameter of `c` as a foreground (`base` 30) or a
/// background (40) colour: the terminal's default (39, 49), a named colour
/// in its short code (30–37, 90–97; `ESC[90m` is palette entry 8 as
/// `ESC[38;5;8m` is), else the 256-colour or RGB form.
pub fn colour(c: Color, base: u8, out: &mut String) {
    let _ = match (c, named(c)) {
        (_, Some(i)) if i < 8 => write!(out, "{}", base + i),
        (_, Some(i)) => write!(out, "{}", base + 60 + i - 8),
        (Color::Indexed(i), _) => write!(out, "{};5;{i}", base + 8),
        (Color::Rgb(r, g, b), _) => write!(out, "{};2;{r};{g};{b}", base + 8),
        // `Reset`, the one left.
        _ => write!(out, "{}", base + 9),
    };
}

/// Each attribute and the SGR parameter that sets it.
pub const MODIFIERS: [(Modifier, &str); 9] = [
    (Modifier::BOLD, "1"),
    (Modifier::DIM, "2"),
    (Modifier::ITALIC, "3"),
    (Modifier::UNDERLINED, "4"),
    (Modifier::SLOW_BLINK, "5"),
    (Modifier::RAPID_BLINK, "6"),
    (Modifier::REVERSED, "7"),
    (Modifier::HIDDEN, "8"),
    (Modifier::CROSSED_OUT, "9"),
];

#[cfg(test)]
mod tests {
    use super::*;

    const NAMED: [Color; 16] = [
        Color::Black,
        Color::Red,
        Color::Green,
        Color::Yellow,
        Color::Blue,
        Color::Magenta,
        Color::Cyan,
        Color::Gray,
        Color::DarkGray,
        Color::LightRed,
        Color::LightGreen,
        Color::LightYellow,
        Color::LightBlue,
        Color::LightMagenta,
        Color::LightCyan,
        Color::White,
    ];

    fn code(c: Color, base: u8) -> String {
        let mut s = String::new();
        colour(c, base, &mut s);
        s
    }

    /// The codes of ECMA-48 and xterm: 30–37 and 40–47 for the first eight
    /// colours, 90–97 and 100–107 for the bright ones, 39 and 49 for the
    /// defaults, `38;5;i` and `38;2;r;g;b` for the others.
    #[test]
    fn colours_get_their_standard_codes() {
        assert_eq!(code(Color::Reset, 30), "39");
        assert_eq!(code(Color::Reset, 40), "49");
        assert_eq!(code(Color::Black, 30), "30");
        assert_eq!(code(Color::Gray, 40), "47");
        assert_eq!(code(Color::DarkGray, 30), "90");
        assert_eq!(code(Color::White, 40), "107");
        assert_eq!(code(Color::Indexed(208), 30), "38;5;208");
        assert_eq!(code(Color::Rgb(1, 2, 3), 40), "48;2;1;2;3");
        // Every named colour, in palette order, on its own code.
        let named: Vec<String> = NAMED
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                assert_eq!(super::named(c), Some(i as u8));
                code(c, 30)
            })
            .collect();
        let want: Vec<String> = (30..38).chain(90..98).map(|c| c.to_string()).collect();
        assert_eq!(named, want);
    }
}
