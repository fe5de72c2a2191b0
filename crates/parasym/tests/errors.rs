//! The pipeline's errors: the cut stage's name, and the messages of symbol and operator errors as
//! the stages give them.

#![allow(clippy::unwrap_used)]

use parasym::pipeline::{Error, OperatorParams, Stage};

/// The cut stage is `intersection` in reports and serialized forms, as before its rename.
#[test]
fn cut_stage_keeps_its_name() {
    assert_eq!(Stage::ThetaCuts.name(), "intersection");
    assert_eq!(
        serde_json::to_string(&Stage::ThetaCuts).unwrap(),
        "\"intersection\""
    );
    let back: Stage = serde_json::from_str("\"intersection\"").unwrap();
    assert_eq!(back, Stage::ThetaCuts);
}

/// A failure to build symbols reads as it did when the stage built them itself.
#[test]
fn symbol_errors_keep_their_messages() {
    let lost = Error::from(density::SymbolError::SetLost);
    assert!(matches!(lost, Error::Model(_)));
    assert_eq!(
        lost.chain(),
        "model: the symbol merger left a grounding set out"
    );
    let repeated = Error::from(density::SymbolError::SetRepeated { set: 3 });
    assert_eq!(
        repeated.chain(),
        "model: the symbol merger returned set 3 twice or out of range"
    );
    let merger = Error::from(density::SymbolError::Merger(pamdp_core::Error::Empty(
        "sets".into(),
    )));
    assert!(matches!(merger, Error::Core(pamdp_core::Error::Empty(_))));
    let a = ndarray::Array2::<f64>::zeros((1, 1));
    let b = ndarray::Array2::<f64>::zeros((1, 2));
    let shape = ndarray::concatenate(ndarray::Axis(0), &[a.view(), b.view()]).unwrap_err();
    let pooling = Error::from(density::SymbolError::Pooling(shape.clone()));
    assert!(matches!(
        pooling,
        Error::StageFailed {
            stage: Stage::Effects,
            ..
        }
    ));
    assert_eq!(
        pooling.chain(),
        Error::stage_failed(Stage::Effects, "pooling a symbol's samples", shape).chain()
    );
}

/// A setting of operator building out of its domain reads as it did when the pipeline
/// checked it itself.
#[test]
fn operator_errors_keep_their_messages() {
    let bad = OperatorParams {
        samples: 0,
        ..OperatorParams::default()
    };
    let e = Error::from(bad.check().unwrap_err());
    assert!(matches!(e, Error::Params(_)));
    assert_eq!(
        e.chain(),
        "invalid pipeline setting: samples and max_combinations must be at least 1"
    );
}
