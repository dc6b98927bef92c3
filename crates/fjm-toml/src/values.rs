//! Value shapes shared by the formats.

use std::fmt;

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer};

/// "One value for every joint, or one per joint": a number or an array of numbers. Its
/// deserializer says so when it gets anything else (an untagged enum would only say that no
/// variant matched).
#[derive(Clone, Debug, PartialEq)]
pub enum NumberOrList {
    /// One number.
    Number(f64),
    /// An array of numbers.
    List(Vec<f64>),
}

struct NumberOrListVisitor;

impl<'de> Visitor<'de> for NumberOrListVisitor {
    type Value = NumberOrList;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number or an array of numbers (one per joint)")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<NumberOrList, E> {
        Ok(NumberOrList::Number(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<NumberOrList, E> {
        Ok(NumberOrList::Number(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<NumberOrList, E> {
        Ok(NumberOrList::Number(v as f64))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<NumberOrList, A::Error> {
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1024));
        while let Some(v) = seq.next_element::<f64>()? {
            out.push(v);
        }
        Ok(NumberOrList::List(out))
    }
}

impl<'de> Deserialize<'de> for NumberOrList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumberOrListVisitor)
    }
}
