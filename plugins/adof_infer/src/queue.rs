//! The batched model sources' requests, run together once a fixed step.
//!
//! [`InferenceQueue`]: the requests of an app's batched model sources, run together once a
//! fixed step in [`adof_gripper::ControlSystems::SourceWork`]: one
//! [`Predictor::predict_batch`] per model over all scenes that asked, each answer put
//! where its source takes it up in the step's second poll.

use std::panic::AssertUnwindSafe;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use adof_learn::{ModelInput, encoding_statistics};
use bevy::prelude::*;

use crate::error::PredictionError;
use crate::predictor::{Prediction, Predictor};

/// Where a queued request's answer is left for its source.
#[derive(Clone, Default)]
pub(crate) struct Ticket(Arc<Mutex<Option<Prediction>>>);

impl Ticket {
    /// The answer, once the queue has run (taken once).
    pub(crate) fn take(&self) -> Option<Prediction> {
        lock(&self.0).take()
    }

    fn answer(&self, prediction: Prediction) {
        *lock(&self.0) = Some(prediction);
    }
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

struct QueuedRequest {
    predictor: Arc<dyn Predictor>,
    input: ModelInput,
    ticket: Ticket,
}

/// What the queue has run so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QueueStatistics {
    /// Forward passes (one per model per step that had requests).
    pub batches: u64,
    /// Inputs predicted.
    pub inputs: u64,
    /// The largest batch.
    pub largest_batch: usize,
    /// Images whose kept encoding stood in for the convs (sent again unchanged, see
    /// [`adof_learn::encoding_cache`]).
    pub reused_encodings: u64,
}

#[derive(Default)]
struct QueueState {
    requests: Vec<QueuedRequest>,
    stats: QueueStatistics,
}

/// The batched model sources' requests of one app (a resource of [`crate::InferPlugin`];
/// clones share the queue).
#[derive(Resource, Clone, Default, Reflect)]
#[reflect(opaque)]
#[reflect(Resource, Default, Clone)]
pub struct InferenceQueue(Arc<Mutex<QueueState>>);

impl InferenceQueue {
    /// Queues `input` for `predictor`; the answer is left in the returned ticket.
    pub(crate) fn submit(&self, predictor: Arc<dyn Predictor>, input: ModelInput) -> Ticket {
        let ticket = Ticket::default();
        lock(&self.0).requests.push(QueuedRequest {
            predictor,
            input,
            ticket: ticket.clone(),
        });
        ticket
    }

    /// Requests waiting.
    pub fn len(&self) -> usize {
        lock(&self.0).requests.len()
    }

    /// Whether no request waits.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// What it has run so far.
    pub fn statistics(&self) -> QueueStatistics {
        lock(&self.0).stats
    }

    /// Runs every waiting request: one batch per model (the same `Arc`), in the order the
    /// requests came. A panic in a batch fails that batch's requests alone.
    pub fn run(&self) {
        let mut remaining = std::mem::take(&mut lock(&self.0).requests);
        while let Some(first) = remaining.first() {
            let model = Arc::as_ptr(&first.predictor).cast::<()>();
            let (batch, rest): (Vec<_>, Vec<_>) = remaining
                .into_iter()
                .partition(|r| Arc::as_ptr(&r.predictor).cast::<()>() == model);
            remaining = rest;
            self.run_batch(batch);
        }
    }

    fn run_batch(&self, batch: Vec<QueuedRequest>) {
        let predictor = batch[0].predictor.clone();
        let (inputs, tickets): (Vec<ModelInput>, Vec<Ticket>) =
            batch.into_iter().map(|r| (r.input, r.ticket)).unzip();
        let before = encoding_statistics();
        let run = std::panic::catch_unwind(AssertUnwindSafe(|| predictor.predict_batch(&inputs)));
        let reused = encoding_statistics().since(before).reused;
        let results: Vec<Result<_, PredictionError>> = match run {
            Ok(results) if results.len() == inputs.len() => results
                .into_iter()
                .map(|r| r.map_err(PredictionError::from))
                .collect(),
            Ok(results) => {
                let error = PredictionError::AnswerCount {
                    answers: results.len(),
                    inputs: inputs.len(),
                };
                vec![Err(error); inputs.len()]
            }
            Err(_) => vec![Err(PredictionError::Panicked); inputs.len()],
        };
        {
            let mut state = lock(&self.0);
            state.stats.batches += 1;
            state.stats.inputs += inputs.len() as u64;
            state.stats.largest_batch = state.stats.largest_batch.max(inputs.len());
            state.stats.reused_encodings += reused;
        }
        for (ticket, result) in tickets.into_iter().zip(results) {
            ticket.answer(Prediction { result });
        }
    }
}

/// Runs the app's queued requests (in `SourceWork`).
pub(crate) fn run_queued_requests(queue: Res<InferenceQueue>) {
    queue.run();
}
