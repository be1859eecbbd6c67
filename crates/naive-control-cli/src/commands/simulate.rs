//! `simulate`: one run, its rows streamed as CSV or held for JSON, and its pictures.

use super::{admit, run_settings};
use crate::args::{SimulateArgs, TrajectoryFormat};
use crate::render;
use anyhow::{Context, Result};
use naive_control::experiment::{Condition, Runner};
use naive_control::params::format_number;
use naive_control::request::simulate::{RowFormat, SimulateRequest};
use naive_control::request::SettingsFrom;
use naive_control::sim::{Row, Trajectory, TrajectoryRecorder};
use std::cell::RefCell;
use std::io::Write;
use std::rc::Rc;

pub(super) fn simulate(args: SimulateArgs) -> Result<()> {
    let format = args.format;
    let request = SimulateRequest {
        controller: args.controller,
        start: [args.q1, args.q2],
        set: args.set,
        config: args.config,
        run: run_settings(&args.run),
        every: args.every,
        format: match format {
            TrajectoryFormat::Csv => RowFormat::Csv,
            TrajectoryFormat::Json => RowFormat::Json,
        },
        svg: args.svg,
        html: args.html,
    };
    let prepared = request.prepare()?;
    let json = format == TrajectoryFormat::Json;
    if !admit(
        &prepared.work,
        &args.run.limits,
        SettingsFrom::Arguments,
        json,
    )? {
        return Ok(());
    }
    let (id, law, config) = (&prepared.id, &prepared.law, &prepared.config);
    // the paper's name beside the id, where the law has one
    let named = match law.definition().properties() {
        Some(properties) => format!("{} ({id})", properties.name),
        None => id.to_string(),
    };
    let [q10, q20] = request.start;
    let (svg, html, every) = (&request.svg, &request.html, request.every);
    let mut plot = request.draws().then(|| PlotRows::new(prepared.plot_stride));
    // CSV rows go out as the run records them; JSON needs them all before it can print.
    let stream = (format == TrajectoryFormat::Csv).then(|| {
        Rc::new(RefCell::new(CsvStream {
            out: render::TrajectoryCsv::new(std::io::stdout().lock()),
            error: None,
            plot: None,
        }))
    });
    let mut recorder = match &stream {
        Some(stream) => {
            stream.borrow_mut().plot = plot.take();
            let sink = Rc::clone(stream);
            TrajectoryRecorder::streaming(every, move |row| sink.borrow_mut().row(row))
        }
        None => TrajectoryRecorder::new(every, prepared.rows as usize),
    };
    let result =
        Runner::condition(&Condition::nominal(), law, config).record(request.start, &mut recorder);
    let trajectory = recorder.finish();
    let plot = match stream {
        Some(stream) => {
            let mut stream = stream.borrow_mut();
            stream.finish()?;
            stream.plot.take()
        }
        None => {
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            match render::write_trajectory_json(&mut out, law, config, &result, &trajectory)
                .and_then(|()| out.flush())
            {
                // A closed pipe (`| head`) is not a failure of ours.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                other => other.context("cannot write to standard output")?,
            }
            plot.map(|mut p| {
                for i in 0..trajectory.len() {
                    p.keep(&trajectory.row(i));
                }
                p
            })
        }
    };
    let title = format!("{named} from ({q10}, {q20}): {}", result.outcome);
    let plotted = plot.map(PlotRows::finish);
    if let (Some(path), Some(plotted)) = (svg, &plotted) {
        // Under the lock of its name, which also removes the temporaries of killed runs.
        let _lock = naive_control::report::staged::lock_folder(path)?;
        naive_control::report::trajectory_plot::draw_trajectory(path, &title, plotted)?;
    }
    if let (Some(path), Some(plotted)) = (html, &plotted) {
        let params = law
            .params()
            .iter()
            .map(|(name, value)| format!("{name} = {}", format_number(value)))
            .collect::<Vec<_>>()
            .join(", ");
        let facts = [
            ("controller", named.clone()),
            ("parameters", params),
            ("initial condition", format!("q1 = {q10}, q2 = {q20}")),
            ("outcome", result.outcome.to_string()),
            (
                "settling time (AST)",
                result
                    .ast()
                    .map_or("—".to_string(), |ast| format!("{ast:.3} s")),
            ),
            (
                "integration",
                format!("RK4, dt = {} s, horizon {} s", config.dt, config.horizon),
            ),
            (
                "version",
                format!("naive-control {}", naive_control::VERSION),
            ),
        ];
        let page = naive_control::report::html::run_page(
            &title,
            &facts,
            &naive_control::report::trajectory_plot::trajectory_charts(plotted),
        );
        let _lock = naive_control::report::staged::lock_folder(path)?;
        naive_control::report::output::write_atomic(path, page.as_bytes())?;
    }
    eprintln!(
        "{id} from ({}, {}): {}",
        format_number(q10),
        format_number(q20),
        result.outcome
    );
    Ok(())
}

/// The rows of a `--svg` figure: every `stride`-th row handed to it, and the last.
struct PlotRows {
    stride: u64,
    seen: u64,
    kept: Trajectory,
    /// the latest row not kept (at most one)
    last: Trajectory,
}

impl PlotRows {
    fn new(stride: u64) -> Self {
        PlotRows {
            stride,
            seen: 0,
            kept: Trajectory::default(),
            last: Trajectory::default(),
        }
    }

    fn keep(&mut self, row: &Row<'_>) {
        self.last.clear();
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push(row);
        } else {
            self.last.push(row);
        }
        self.seen += 1;
    }

    fn finish(mut self) -> Trajectory {
        if !self.last.is_empty() {
            self.kept.push(&self.last.row(0));
        }
        self.kept
    }
}

/// CSV rows written to stdout as a run records them; the first write error is kept and stops
/// the writing (a closed pipe ends the command quietly, see [`crate::ClosedPipe`]).
struct CsvStream {
    out: render::TrajectoryCsv<std::io::StdoutLock<'static>>,
    error: Option<csv::Error>,
    plot: Option<PlotRows>,
}

impl CsvStream {
    fn row(&mut self, row: &Row<'_>) {
        if let Some(plot) = self.plot.as_mut() {
            plot.keep(row);
        }
        if self.error.is_none() {
            self.error = self.out.row(row).err();
        }
    }

    fn finish(&mut self) -> Result<()> {
        crate::check_stdout_open()?;
        if let Some(error) = self.error.take() {
            if !matches!(error.kind(), csv::ErrorKind::Io(_)) {
                return Err(error).context("cannot write to standard output");
            }
            if let csv::ErrorKind::Io(e) = error.into_kind() {
                return Err(crate::stdout_error(e));
            }
        }
        self.out.flush().map_err(crate::stdout_error)
    }
}
