//! Class labels in group and material names, shared by the glTF and OBJ readers and writers.

use crate::Class;

/// The name our exporters give a class's group and material, `"{id}_{name}"` (`"14_plant"`): the
/// id keeps it unambiguous, the name keeps it readable in a viewer's outliner.
pub(super) fn class_label(class: Class) -> String {
    format!("{}_{}", class.index(), class.name())
}

/// The class a group or material name stands for, if it names one exactly.
///
/// Accepts `14_plant`, `plant`, `14`, and each of those after a `class_` prefix, in any case,
/// ignoring a Blender-style copy suffix (`plant.001`). An id above 40, or an id and a name that
/// disagree (`3_plant`), name no class: guessing there would mislabel faces silently.
pub(super) fn parse_class_label(name: &str) -> Option<Class> {
    let lower = name.trim().to_ascii_lowercase();
    let base = strip_copy_suffix(&lower);
    let base = base.strip_prefix("class_").unwrap_or(base);
    if let Some(class) = Class::from_name(base) {
        return Some(class);
    }
    let digits_end = base
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(base.len());
    let (digits, rest) = base.split_at(digits_end);
    let class = Class::from_id(digits.parse().ok()?)?;
    match rest {
        "" => Some(class),
        _ => (rest.strip_prefix('_') == Some(class.name())).then_some(class),
    }
}

/// `"chair.001"` -> `"chair"`: Blender renames duplicated materials so.
fn strip_copy_suffix(name: &str) -> &str {
    match name.rsplit_once('.') {
        Some((head, tail)) if !tail.is_empty() && tail.bytes().all(|b| b.is_ascii_digit()) => head,
        _ => name,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_parse_leniently_but_exactly() {
        for name in [
            "14_plant",
            "plant",
            "14",
            "class_14_plant",
            "Class_Plant",
            "PLANT.003",
        ] {
            assert_eq!(parse_class_label(name), Some(Class::PLANT), "{name}");
        }
        assert_eq!(
            parse_class_label("13_chest_of_drawers"),
            Some(Class::CHEST_OF_DRAWERS)
        );
        for name in [
            "3_plant",
            "41",
            "41_misc",
            "houseplant",
            "",
            "_plant",
            "14_",
        ] {
            assert_eq!(parse_class_label(name), None, "{name}");
        }
    }

    #[test]
    fn every_class_label_parses_back() {
        for id in 0..crate::class::NAMES.len() as u8 {
            assert_eq!(parse_class_label(&class_label(Class(id))), Some(Class(id)));
        }
    }
}
