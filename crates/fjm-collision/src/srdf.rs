//! MoveIt SRDF `<disable_collisions link1=".." link2=".."/>` elements.

use crate::CollisionError;

/// One `<disable_collisions>`: the two links and the element's line in the file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct DisabledPair {
    pub(crate) link1: String,
    pub(crate) link2: String,
    pub(crate) line: u32,
}

/// Every `<disable_collisions>` of an SRDF, in document order.
///
/// # Errors
/// [`CollisionError::Srdf`] (without a path) for text that is not XML or an element without
/// both links.
pub(crate) fn disabled_pairs(srdf: &str) -> Result<Vec<DisabledPair>, CollisionError> {
    let err = |message: String| CollisionError::Srdf { path: None, message };
    let doc = roxmltree::Document::parse(srdf).map_err(|e| err(format!("not well-formed XML: {e}")))?;
    let mut out = Vec::new();
    for d in doc.descendants().filter(|n| n.has_tag_name("disable_collisions")) {
        let line = doc.text_pos_at(d.range().start).row;
        let (Some(a), Some(b)) = (d.attribute("link1"), d.attribute("link2")) else {
            return Err(err(format!("<disable_collisions> (line {line}) needs link1 and link2")));
        };
        out.push(DisabledPair { link1: a.to_string(), link2: b.to_string(), line });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_lines_and_errors() {
        let p = disabled_pairs("<robot>\n<disable_collisions link1=\"a\" link2=\"b\" reason=\"Never\"/>\n<other/></robot>").unwrap();
        assert_eq!(p, [DisabledPair { link1: "a".into(), link2: "b".into(), line: 2 }]);
        assert!(disabled_pairs("<robot><disable_collisions link1=\"a\"/></robot>").unwrap_err().to_string().contains("line 1"));
        assert!(disabled_pairs("<robot").unwrap_err().to_string().starts_with("SRDF: not well-formed XML"));
    }
}
