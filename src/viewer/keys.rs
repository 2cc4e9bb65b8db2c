//! The keys, as the original program has them, and what each does. One table: the window's
//! help overlay, `view --help` and the README list it.

/// What a key asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    /// Run or pause.
    RunPause,
    /// One step (pauses first).
    Step,
    /// Fast: as many steps as the frame allows, the world not drawn between them.
    Fast,
    /// Sensors drawn or not.
    Sensors,
    /// Heart trails drawn or not.
    Trails,
    /// The info overlay (step, rates, population) shown or not.
    Info,
    /// Save the window as a PNG frame.
    SaveFrame,
    /// Write the world: a checkpoint and an original-format file.
    WriteWorld,
    /// Read creatures from a file into the world.
    ReadCreatures,
    /// Back to the world as it was opened.
    Initial,
    /// Quit.
    Quit,
    /// The help overlay shown or not.
    Help,
    /// The selected creature followed by the view, or not.
    Follow,
    /// The view fitted to the whole world again.
    FitView,
    /// Export the selected creature as a creature file.
    ExportCreature,
}

/// Each key (as typed), its action, and what to say about it.
pub const KEYS: &[(&str, Action, &str)] = &[
    ("space", Action::RunPause, "run / pause"),
    ("s", Action::Step, "single step"),
    (
        "f",
        Action::Fast,
        "fast: no drawing between steps (again: normal)",
    ),
    ("x", Action::Sensors, "sensors"),
    ("t", Action::Trails, "trails"),
    ("d", Action::Info, "info overlay"),
    ("p", Action::SaveFrame, "save a PNG frame"),
    (
        "w",
        Action::WriteWorld,
        "write the world (checkpoint and original-format file)",
    ),
    ("r", Action::ReadCreatures, "read creatures from a file"),
    ("i", Action::Initial, "back to the initial world"),
    ("e", Action::ExportCreature, "export the selected creature"),
    ("c", Action::Follow, "follow the selected creature"),
    ("0", Action::FitView, "fit the whole world"),
    ("h ?", Action::Help, "this help"),
    ("q", Action::Quit, "quit"),
];

/// The action of a typed character, if any (`h` and `?` both give help).
pub fn action_of(text: &str) -> Option<Action> {
    if text == " " {
        return Some(Action::RunPause);
    }
    KEYS.iter()
        .find(|(k, _, _)| *k != "space" && k.split(' ').any(|k| k == text))
        .map(|&(_, a, _)| a)
}

/// The keys as lines of text, for the help overlay and `--help`.
pub fn help_lines() -> Vec<String> {
    let mut lines: Vec<String> = KEYS
        .iter()
        .map(|(k, _, what)| format!("{k:>5}  {what}"))
        .collect();
    lines.push("click a creature to select it; drag to pan, wheel to zoom".to_string());
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_has_one_action_and_the_original_keys_are_there() {
        for key in ["s", "f", "x", "t", "d", "p", "w", "r", "i", "q", "h", "?"] {
            assert!(action_of(key).is_some(), "{key}");
        }
        assert_eq!(action_of(" "), Some(Action::RunPause));
        assert_eq!(action_of("?"), action_of("h"));
        assert_eq!(action_of("z"), None);
        let mut seen = std::collections::HashSet::new();
        for (_, a, _) in KEYS {
            assert!(seen.insert(*a), "{a:?} twice");
        }
    }
}
