//! One colour per creature type, the same in every picture, plot and replay: type `i` gets hue
//! 30° + ((120° + i × 137.5°) mod 300°) (the golden angle, so neighbouring indices differ
//! strongly; the reds from 330° to 30° are left to the hearts; type 0, the lone ancestor of the
//! paper's world, is green as in its Figure 3), and food types (bodies without a mouth) are grey.

use crate::pictures::canvas::Colour;

/// The colour of type `index`; grey for a food type.
pub fn type_colour(index: u32, food: bool) -> Colour {
    if food {
        return Colour::GREY;
    }
    let hue = 30.0 + (120.0 + f64::from(index) * 137.507_764_050_037_85) % 300.0;
    // Alternate lightness a little so that hues that come round again stay apart.
    let l = [0.42, 0.52, 0.36][(index % 3) as usize];
    Colour::hsl(hue, 0.75, l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ancestor_is_green_and_food_grey() {
        let Colour(r, g, b) = type_colour(0, false);
        assert!(g > r && g > b, "{r} {g} {b}");
        assert_eq!(type_colour(5, true), Colour::GREY);
        assert_ne!(type_colour(1, false), type_colour(2, false));
        // No type is the hearts' red.
        for i in 0..1000 {
            let Colour(r, g, b) = type_colour(i, false);
            assert!(!(r > 150 && g < 90 && b < 90), "type {i}: {r} {g} {b}");
        }
    }
}
