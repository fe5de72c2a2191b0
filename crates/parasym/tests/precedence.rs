//! The builder's precedence between the clustering scale chosen from the data
//! (`PipelineBuilder::auto_scale`) and the stages whose DBSCAN it replaces.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use ndarray::ArrayView2;
use parasym::pipeline::{Error, Pipeline, SymbolMerger};

fn partitioner() -> partition::ThetaPartitioner {
    partition::PartitionParams::catapult().check().unwrap()
}

fn refused(built: Result<Pipeline, Error>, stage: &str) {
    match built {
        Err(Error::Params(m)) => {
            assert!(m.contains(&format!("`{stage}`")), "{m}");
            assert!(m.contains("auto_scale"), "{m}");
        }
        other => panic!("{stage} after auto_scale: {other:?}"),
    }
}

#[test]
fn a_partitioner_or_start_clustering_after_the_scale_is_refused() {
    let b = || Pipeline::builder().unwrap().auto().unwrap();
    refused(b().partitioner(partitioner()).build(), "partitioner");
    refused(
        b().start_clusters(partition::DbscanParams::catapult())
            .build(),
        "start_clusters",
    );
    // `dbscan` sets the partitioner, merger and start clustering at once.
    refused(
        b().dbscan(partition::DbscanParams::catapult())
            .unwrap()
            .build(),
        "partitioner",
    );
}

#[test]
fn the_scale_replaces_what_was_set_before_it() {
    let pipe = Pipeline::builder()
        .unwrap()
        .partitioner(partitioner())
        .start_clusters(partition::DbscanParams::catapult())
        .merger(density::KsMerger::default())
        .auto()
        .unwrap()
        .build()
        .unwrap();
    let scale = pipe.auto_scale.expect("the scale is on");
    assert!(
        !scale.own_merger,
        "a merger set before the scale is replaced"
    );
    // The presets set the scale last: `parasym learn`'s default builds.
    let auto = parasym::pipeline::Preset::Auto
        .builder(&parasym::pipeline::Overrides::default())
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(auto.auto_scale.map(|a| a.own_merger), Some(false));
}

/// Counts its calls and merges nothing.
struct Counting(Arc<AtomicUsize>);

impl SymbolMerger for Counting {
    fn groups(&self, sets: &[ArrayView2<'_, f64>]) -> pamdp_core::Result<Vec<Vec<usize>>> {
        self.0.fetch_add(1, Ordering::Relaxed);
        Ok((0..sets.len()).map(|i| vec![i]).collect())
    }
}

#[test]
fn a_merger_after_the_scale_merges_the_symbols() {
    let data = common::dataset(600, 3);
    let calls = Arc::new(AtomicUsize::new(0));
    let pipe = Pipeline::builder()
        .unwrap()
        .auto()
        .unwrap()
        .precondition(
            classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap(),
        )
        .merger(Counting(calls.clone()))
        .build()
        .unwrap();
    assert_eq!(pipe.auto_scale.map(|a| a.own_merger), Some(true));
    let learned = pipe.learn(&data).unwrap();
    assert!(calls.load(Ordering::Relaxed) > 0, "the merger was asked");
    // It merges nothing: every grounding set of a factor is its own symbol, at least as many
    // as the scale's own merger gives.
    let own = Pipeline::builder()
        .unwrap()
        .auto()
        .unwrap()
        .precondition(
            classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap(),
        )
        .build()
        .unwrap()
        .learn(&data)
        .unwrap();
    assert!(learned.model.symbols.len() >= own.model.symbols.len());
}
