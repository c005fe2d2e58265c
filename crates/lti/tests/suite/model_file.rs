//! The model file form: parsing, errors naming the field, round trip.

use cefas_lti::convert::Model;
use cefas_lti::model_file::{model_from_str, model_to_value};
use cefas_lti::LtiError;

#[test]
fn parses_the_three_forms() {
    let t = model_from_str(r#"{"tf": {"num": [1, 2], "den": [1, 3, 2]}, "ts": null}"#).unwrap();
    assert!(matches!(t, Model::Tf(_)));
    let s =
        model_from_str(r#"{"ss": {"a": [[0, 1], [-2, -3]], "b": [[0], [1]], "c": [[1, 0]], "d": [[0]]}, "ts": 0.1}"#)
            .unwrap();
    match &s {
        Model::Ss(m) => {
            assert_eq!(m.n_states(), 2);
            assert_eq!(m.ts(), Some(0.1));
        }
        _ => panic!("expected ss"),
    }
    let z = model_from_str(r#"{"zpk": {"z": [[-1, 0]], "p": [[-2, 1], [-2, -1]], "k": 3}}"#).unwrap();
    assert!(matches!(z, Model::Zpk(_)));
    for m in [t, s, z] {
        let v = model_to_value(&m);
        let back = model_from_str(&v.to_string()).unwrap();
        assert_eq!(back, m);
    }
}

fn parse_err(s: &str) -> String {
    match model_from_str(s) {
        Err(LtiError::Parse(m)) => m,
        other => panic!("expected a parse error for {s}, got {other:?}"),
    }
}

#[test]
fn errors_name_the_field() {
    assert!(parse_err(r#"{"tf": {"num": [1], "den": [1, "x"]}}"#).contains("tf.den[1]"));
    assert!(parse_err(r#"{"tf": {"num": [1]}}"#).contains("tf.den"));
    assert!(parse_err(r#"{"tf": {"num": [1], "den": [0, 0]}}"#).contains("tf.den"));
    assert!(parse_err(r#"{"tf": {"num": [1], "den": [1]}, "ts": -1}"#).contains("ts"));
    assert!(parse_err(r#"{"tf": {"num": [1], "den": [1]}, "bogus": 1}"#).contains("bogus"));
    assert!(parse_err(r#"{"ss": {"a": [[1, 2]], "b": [[1]], "c": [[1]]}}"#).contains("ss"));
    assert!(parse_err("not json").contains("JSON"));
}
