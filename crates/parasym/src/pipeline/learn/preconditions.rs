//! Stage 2 of `learn`: a precondition classifier per partition (§IV-A step 2), each fitted and
//! checked by [`classify::fit_partition`] with the pipeline's learner.

use std::sync::Arc;

use pamdp_core::PreconditionModel;
use rayon::prelude::*;

use super::partition::Partitioned;
use crate::pipeline::{Error, Pipeline, Stage};

/// The partitions with a precondition each (a piece of a partition shares its parent's).
pub(crate) struct Preconditioned {
    pub(crate) parts: Partitioned,
    pub(crate) preconditions: Vec<Arc<dyn PreconditionModel>>,
}

/// Fits every partition's precondition, in parallel; partition `i`'s fit is seeded with task
/// `1_000_000 + i` of the pipeline's seed, so the models do not depend on the thread count.
pub(super) fn fit(pipe: &Pipeline, parts: Partitioned) -> Result<Preconditioned, Error> {
    let _s = tracing::info_span!("preconditions", partitions = parts.len()).entered();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let preconditions = (0..parts.len())
        .into_par_iter()
        .map(|i| {
            let (k, p) = parts.place(i);
            let sp = &parts.skills[k];
            let seed = pamdp_core::rng::task_seed(pipe.seed, 1_000_000 + i as u64);
            let model = classify::fit_partition(
                pipe.precondition.as_ref(),
                &sp.data,
                &sp.partitions,
                p,
                pipe.min_partition_samples,
                seed,
            )
            .map_err(|e| Error::stage_failed(Stage::Preconditions, format!("partition {i}"), e));
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            pipe.report("preconditions (partitions)", n, parts.len());
            model.map(Arc::from)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Preconditioned {
        parts,
        preconditions,
    })
}
