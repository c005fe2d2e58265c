//! [`to_json_value`]: any `Serialize` value as a JSON value whose non-finite floats are named (`"inf"`, `"-inf"`,
//! `"nan"`, [`super::json_f64`]) instead of `null`.
//!
//! `serde_json::to_value` writes every non-finite `f64` as `null` (JSON has no infinity), so an infinite gain
//! margin and a failed computation would print alike. This serializer builds the same [`Value`] tree as
//! `serde_json::to_value` (maps, sequences, externally tagged enums, `None` as `null`) except that `f32`/`f64`
//! go through [`super::json_f64`]. Map keys follow serde_json: strings, and integers, booleans and finite floats
//! written as strings.

use serde::ser::{self, Error as _, Serialize};
use serde_json::{Map, Value};

/// `value` as a [`Value`] with non-finite floats spelled `"inf"`, `"-inf"`, `"nan"`: the one serialization of
/// results to JSON (model structs, steady states, summaries). Deserializing such a document back into `f64`
/// fields needs the names to be accepted; the CLI only writes these documents.
///
/// # Errors
/// What `serde_json::to_value` refuses: a map key that is not a string, number or boolean, or a custom
/// `Serialize` implementation's own error.
pub fn to_json_value<T: Serialize + ?Sized>(value: &T) -> Result<Value, serde_json::Error> {
    value.serialize(NamedFloats)
}

/// The serializer behind [`to_json_value`].
struct NamedFloats;

type Error = serde_json::Error;

fn plain<T: Serialize + ?Sized>(v: &T) -> Result<Value, Error> {
    serde_json::to_value(v)
}

/// A sequence (also tuples and tuple structs), then optionally wrapped as `{variant: [...]}`.
struct SeqOut {
    items: Vec<Value>,
    variant: Option<&'static str>,
}

/// A map or struct, then optionally wrapped as `{variant: {...}}`.
struct MapOut {
    map: Map<String, Value>,
    key: Option<String>,
    variant: Option<&'static str>,
}

fn tagged(variant: Option<&'static str>, v: Value) -> Value {
    match variant {
        Some(name) => {
            let mut m = Map::new();
            m.insert(name.to_string(), v);
            Value::Object(m)
        }
        None => v,
    }
}

fn key_string(k: Value) -> Result<String, Error> {
    match k {
        Value::String(s) => Ok(s),
        Value::Number(n) => Ok(n.to_string()),
        Value::Bool(b) => Ok(b.to_string()),
        other => Err(Error::custom(format!("a JSON map key must be a string, not {other}"))),
    }
}

macro_rules! delegate {
    ($($name:ident($t:ty);)*) => {
        $(fn $name(self, v: $t) -> Result<Value, Error> { plain(&v) })*
    };
}

impl ser::Serializer for NamedFloats {
    type Ok = Value;
    type Error = Error;
    type SerializeSeq = SeqOut;
    type SerializeTuple = SeqOut;
    type SerializeTupleStruct = SeqOut;
    type SerializeTupleVariant = SeqOut;
    type SerializeMap = MapOut;
    type SerializeStruct = MapOut;
    type SerializeStructVariant = MapOut;

    delegate! {
        serialize_bool(bool); serialize_i8(i8); serialize_i16(i16); serialize_i32(i32); serialize_i64(i64);
        serialize_i128(i128); serialize_u8(u8); serialize_u16(u16); serialize_u32(u32); serialize_u64(u64);
        serialize_u128(u128); serialize_char(char); serialize_str(&str); serialize_bytes(&[u8]);
    }

    fn serialize_f32(self, v: f32) -> Result<Value, Error> {
        Ok(super::json_f64(f64::from(v)))
    }

    fn serialize_f64(self, v: f64) -> Result<Value, Error> {
        Ok(super::json_f64(v))
    }

    fn serialize_none(self) -> Result<Value, Error> {
        Ok(Value::Null)
    }

    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<Value, Error> {
        v.serialize(self)
    }

    fn serialize_unit(self) -> Result<Value, Error> {
        Ok(Value::Null)
    }

    fn serialize_unit_struct(self, _: &'static str) -> Result<Value, Error> {
        Ok(Value::Null)
    }

    fn serialize_unit_variant(self, _: &'static str, _: u32, variant: &'static str) -> Result<Value, Error> {
        Ok(Value::String(variant.to_string()))
    }

    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> Result<Value, Error> {
        v.serialize(self)
    }

    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<Value, Error> {
        Ok(tagged(Some(variant), v.serialize(self)?))
    }

    fn serialize_seq(self, len: Option<usize>) -> Result<SeqOut, Error> {
        Ok(SeqOut {
            items: Vec::with_capacity(len.unwrap_or(0).min(1 << 16)),
            variant: None,
        })
    }

    fn serialize_tuple(self, len: usize) -> Result<SeqOut, Error> {
        self.serialize_seq(Some(len))
    }

    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<SeqOut, Error> {
        self.serialize_seq(Some(len))
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<SeqOut, Error> {
        let mut s = self.serialize_seq(Some(len))?;
        s.variant = Some(variant);
        Ok(s)
    }

    fn serialize_map(self, _: Option<usize>) -> Result<MapOut, Error> {
        Ok(MapOut {
            map: Map::new(),
            key: None,
            variant: None,
        })
    }

    fn serialize_struct(self, _: &'static str, len: usize) -> Result<MapOut, Error> {
        self.serialize_map(Some(len))
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<MapOut, Error> {
        let mut m = self.serialize_map(None)?;
        m.variant = Some(variant);
        Ok(m)
    }
}

impl SeqOut {
    fn push<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
        self.items.push(v.serialize(NamedFloats)?);
        Ok(())
    }

    fn done(self) -> Result<Value, Error> {
        Ok(tagged(self.variant, Value::Array(self.items)))
    }
}

macro_rules! seq_impl {
    ($($tr:ident :: $m:ident;)*) => {
        $(impl ser::$tr for SeqOut {
            type Ok = Value;
            type Error = Error;
            fn $m<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
                self.push(v)
            }
            fn end(self) -> Result<Value, Error> {
                self.done()
            }
        })*
    };
}

seq_impl! {
    SerializeSeq::serialize_element;
    SerializeTuple::serialize_element;
    SerializeTupleStruct::serialize_field;
    SerializeTupleVariant::serialize_field;
}

impl MapOut {
    fn field<T: Serialize + ?Sized>(&mut self, key: &str, v: &T) -> Result<(), Error> {
        self.map.insert(key.to_string(), v.serialize(NamedFloats)?);
        Ok(())
    }

    fn done(self) -> Result<Value, Error> {
        Ok(tagged(self.variant, Value::Object(self.map)))
    }
}

impl ser::SerializeMap for MapOut {
    type Ok = Value;
    type Error = Error;

    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Error> {
        self.key = Some(key_string(key.serialize(NamedFloats)?)?);
        Ok(())
    }

    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
        let key = self
            .key
            .take()
            .ok_or_else(|| Error::custom("a map value without its key"))?;
        self.field(&key, v)
    }

    fn end(self) -> Result<Value, Error> {
        self.done()
    }
}

macro_rules! struct_impl {
    ($($tr:ident;)*) => {
        $(impl ser::$tr for MapOut {
            type Ok = Value;
            type Error = Error;
            fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Result<(), Error> {
                self.field(key, v)
            }
            fn end(self) -> Result<Value, Error> {
                self.done()
            }
        })*
    };
}

struct_impl! {
    SerializeStruct;
    SerializeStructVariant;
}

#[cfg(test)]
mod tests {
    use super::to_json_value;
    use serde::Serialize;
    use serde_json::json;
    use std::collections::BTreeMap;

    #[derive(Serialize)]
    enum Shape {
        Unit,
        Wrap(f64),
        Pair(f64, f32),
        Named { gain: f64 },
    }

    #[derive(Serialize)]
    struct Doc {
        margin: f64,
        fit: f32,
        failed: f64,
        absent: Option<f64>,
        present: Option<f64>,
        list: Vec<f64>,
        shapes: Vec<Shape>,
        by_rank: BTreeMap<u32, f64>,
        #[serde(flatten)]
        extra: BTreeMap<String, f64>,
        pair: (u8, f64),
        name: &'static str,
    }

    /// Non-finite floats are named at every depth; the rest is exactly `serde_json::to_value`'s tree.
    #[test]
    fn non_finite_floats_are_named_everywhere_and_the_rest_is_serde_json() {
        let d = Doc {
            margin: f64::INFINITY,
            fit: f32::NEG_INFINITY,
            failed: f64::NAN,
            absent: None,
            present: Some(f64::NAN),
            list: vec![1.5, f64::NEG_INFINITY],
            shapes: vec![
                Shape::Unit,
                Shape::Wrap(f64::INFINITY),
                Shape::Pair(2.0, f32::NAN),
                Shape::Named { gain: f64::NAN },
            ],
            by_rank: BTreeMap::from([(3, f64::INFINITY)]),
            extra: BTreeMap::from([("k".to_string(), f64::NAN)]),
            pair: (7, -0.5),
            name: "x",
        };
        let v = to_json_value(&d).unwrap();
        assert_eq!(
            v,
            json!({
                "margin": "inf", "fit": "-inf", "failed": "nan", "absent": null, "present": "nan",
                "list": [1.5, "-inf"],
                "shapes": ["Unit", {"Wrap": "inf"}, {"Pair": [2.0, "nan"]}, {"Named": {"gain": "nan"}}],
                "by_rank": {"3": "inf"}, "k": "nan", "pair": [7, -0.5], "name": "x"
            })
        );
        // Finite documents are identical to serde_json's.
        let finite = Doc {
            margin: 1.0,
            fit: 0.5,
            failed: 2.0,
            present: Some(3.0),
            list: vec![],
            shapes: vec![Shape::Named { gain: 1.0 }],
            extra: BTreeMap::new(),
            by_rank: BTreeMap::new(),
            ..d
        };
        assert_eq!(to_json_value(&finite).unwrap(), serde_json::to_value(&finite).unwrap());
    }
}
