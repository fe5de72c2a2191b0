//! The builder's precedence between the clustering scale chosen from the data
//! (`PipelineBuilder::auto_scale`) and the stages whose DBSCAN it replaces, and between the
//! presets and the stages of one's own that no preset replaces (the θ cuts, the start
//! clustering and operator building).

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use ndarray::ArrayView2;
use pamdp_core::{OperatorBuilder, StartClusterer, ThetaCutter};
use parasym::pipeline::{Error, Pipeline, PipelineBuilder, SymbolMerger};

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
        !scale.own_merger(),
        "a merger set before the scale is replaced"
    );
    // The presets set the scale last: `parasym learn`'s default builds.
    let auto = parasym::pipeline::Preset::Auto
        .builder(&parasym::pipeline::Overrides::default())
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(auto.auto_scale.map(|a| a.own_merger()), Some(false));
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
    assert_eq!(pipe.auto_scale.map(|a| a.own_merger()), Some(true));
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

/// A fast precondition learner, for the tests that learn.
fn fast() -> classify::SvmPreconditionLearner {
    classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap()
}

/// Counts its calls and cuts as `intersect`'s cuts do.
struct CountingCutter(Arc<AtomicUsize>, intersect::CutSearch);

impl ThetaCutter for CountingCutter {
    fn cuts(
        &self,
        parts: &[(&pamdp_core::SkillData, &pamdp_core::Partition)],
        preconditions: &[&dyn pamdp_core::PreconditionModel],
        min_side: usize,
    ) -> pamdp_core::Result<Vec<Vec<pamdp_core::PairCut>>> {
        self.0.fetch_add(1, Ordering::Relaxed);
        self.1.cuts(parts, preconditions, min_side)
    }

    fn min_tolerance(&self) -> f64 {
        self.1.min_tolerance()
    }

    fn min_gain(&self) -> f64 {
        self.1.min_gain()
    }
}

/// Counts its calls and clusters as DBSCAN does.
#[derive(Debug)]
struct CountingClusterer(Arc<AtomicUsize>, partition::Dbscan);

impl StartClusterer for CountingClusterer {
    fn clusters(&self, rows: ArrayView2<'_, f64>) -> pamdp_core::Result<Vec<Vec<usize>>> {
        self.0.fetch_add(1, Ordering::Relaxed);
        StartClusterer::clusters(&self.1, rows)
    }

    fn radius(&self) -> f64 {
        self.1.radius()
    }
}

/// Counts its calls and builds as `density`'s operator building does.
struct CountingBuilder(Arc<AtomicUsize>, density::operators::CombinationBuilder);

impl OperatorBuilder for CountingBuilder {
    fn build(
        &self,
        partitions: &[pamdp_core::PartitionInput<'_>],
        factors: &[pamdp_core::grounding::Factor],
        symbols: &[pamdp_core::grounding::SymbolGrounding],
        seed: u64,
    ) -> pamdp_core::Result<pamdp_core::BuiltOperators> {
        self.0.fetch_add(1, Ordering::Relaxed);
        self.1.build(partitions, factors, symbols, seed)
    }

    fn min_probability(&self) -> f64 {
        self.1.min_probability()
    }
}

/// The presets set after a stage of one's own: none of them may replace it.
fn presets_after(b: PipelineBuilder) -> PipelineBuilder {
    b.coffee()
        .unwrap()
        .dbscan(partition::DbscanParams::coffee())
        .unwrap()
        .start_clusters(partition::DbscanParams::catapult())
        .intersection(intersect::CutParams::default())
        .operators(parasym::pipeline::OperatorParams::default())
        .auto()
        .unwrap()
        .precondition(fast())
}

/// Learns with `b` and says whether the counter moved.
fn learn_counts(b: PipelineBuilder, calls: &AtomicUsize) -> bool {
    let pipe = b.build().unwrap();
    pipe.learn(&common::dataset(600, 3)).unwrap();
    calls.load(Ordering::Relaxed) > 0
}

#[test]
fn a_cutter_of_ones_own_survives_every_preset() {
    let calls = Arc::new(AtomicUsize::new(0));
    let own = CountingCutter(
        calls.clone(),
        intersect::CutParams::default().check().unwrap(),
    );
    let b = presets_after(Pipeline::builder().unwrap().cutter(own));
    assert!(
        learn_counts(b.theta_epsilon(0.02), &calls),
        "the cutter was asked"
    );
}

#[test]
fn a_start_clusterer_of_ones_own_survives_every_preset_and_the_scale() {
    let calls = Arc::new(AtomicUsize::new(0));
    let dbscan = partition::DbscanParams {
        eps: 1.0,
        min_samples: 5,
    };
    let own = CountingClusterer(calls.clone(), dbscan.check().unwrap());
    let b = presets_after(Pipeline::builder().unwrap().start_clusterer(own));
    assert!(learn_counts(b, &calls), "the start clusterer was asked");
    // Set after the scale, it is kept too (the scale replaces only DBSCAN settings).
    let calls = Arc::new(AtomicUsize::new(0));
    let own = CountingClusterer(calls.clone(), dbscan.check().unwrap());
    let b = Pipeline::builder()
        .unwrap()
        .auto()
        .unwrap()
        .precondition(fast())
        .start_clusterer(own);
    assert!(learn_counts(b, &calls), "the start clusterer was asked");
}

#[test]
fn an_operator_builder_of_ones_own_survives_every_preset() {
    let calls = Arc::new(AtomicUsize::new(0));
    let own = CountingBuilder(
        calls.clone(),
        parasym::pipeline::OperatorParams::default()
            .check()
            .unwrap(),
    );
    let b = presets_after(Pipeline::builder().unwrap().operator_builder(own));
    assert!(learn_counts(b, &calls), "the operator builder was asked");
}
