//! The command line, declared with clap. Numbers arrive typed: each is parsed and, where its
//! range is the command line's own, checked by a value parser below, so a bad value is refused
//! by clap naming the flag, the value and the reason. Ranges that depend on the physics (a
//! positive step, a positive mass) are the library's to check.

use clap::{Args, Parser, Subcommand, ValueEnum};
use naive_control::error::{ConfigError, Field};
use naive_control::experiment::suite::TestId;
use naive_control::setup::list_items;
use std::path::PathBuf;

/// Naive control of the double integrator: controllers tuned under ideal conditions,
/// simulated under non-ideal ones (Rao & Bernstein, IEEE CSM 2001).
#[derive(Debug, Parser)]
#[command(
    name = "naive-control",
    version,
    about = "Naive control of the double integrator: controllers tuned under ideal conditions, simulated under non-ideal ones (Rao & Bernstein, IEEE CSM 2001)",
    long_about = None
)]
#[command(
    after_help = "Example:\n  naive-control reproduce            # the whole study into report/\n  naive-control nominal --controllers pd,csmc"
)]
pub struct Cli {
    /// the command
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the controllers with their Table 1 properties and tuning parameters.
    #[command(after_help = "Example:\n  naive-control list\n  naive-control list --format json")]
    List(ListArgs),
    /// Run the nominal study (Table 1): every controller from the 20 initial conditions.
    #[command(
        after_help = "Example:\n  naive-control nominal --controllers pd,lqg-fsf --set pd.k1=1.2 --format json"
    )]
    Nominal(NominalArgs),
    /// Sweep a test over its grid (the tests are named from the library's rows).
    #[command(
        about = sweep_about(),
        after_help = "Example:\n  naive-control sweep mass --format json\n  naive-control sweep delay --controllers pd,homogeneous --values 0.1,0.3\n  naive-control sweep appendage --m0 0.2 --values 1,4,8\n  naive-control sweep disturbance-step --controllers pd,pid --values 0.5\n  naive-control sweep command-sine --frequency 0.05 --amplitude 2"
    )]
    Sweep(SweepArgs),
    /// Run a study file: the run settings, initial conditions, controllers (built-in, or
    /// linear ones given as matrices or a transfer function), a condition and a sweep, in one
    /// TOML file (see studies/README.md).
    #[command(
        after_help = "Example:\n  naive-control run studies/example.toml\n  naive-control run studies/paper/mass.toml --format csv\n  naive-control run studies/mass-delay.toml --set pd.k1=2 --dry-run\n  naive-control run studies/lead-vs-pd.toml --set 'lead.d[0][0]=-2' --figures lead-figures"
    )]
    Run(RunArgs),
    /// Find each controller's margins: how far the parameter of each one-parameter
    /// stabilization test may move from its nominal value before some initial condition stops
    /// settling (bracketing from the nominal, then bisection; a coarse grid checks that the
    /// region is one interval).
    #[command(
        after_help = "Example:\n  naive-control margins --controllers pd,homogeneous --format markdown\n  naive-control margins --tests mass,delay --tol 0.005 --format json\n  naive-control margins --study studies/lead-vs-pd.toml --tests delay\n  naive-control margins studies/lagged-actuator.toml --key 'plant.a[2][2]' --key delay"
    )]
    Margins(MarginsArgs),
    /// Monte Carlo: several uncertainties at once, sampled by Latin hypercube; per controller
    /// the probability that every initial condition settles (95 % Wilson interval), NAST
    /// quantiles and the worst sample. Prints JSON lines: a header, one line per sample as it
    /// finishes, and the summary.
    #[command(
        after_help = "Distributions: uniform:LO:HI, log-uniform:LO:HI, normal:MEAN:SD:LO:HI (truncated to [LO, HI]);\nkeys: those of a study file's [condition] (mass, delay, noise.sigma, appendage.k, rate_limit, …).\nA study file gives them in an [uncertain] table (see studies/README.md).\n\nExample:\n  naive-control montecarlo --samples 1000 --controllers pd,homogeneous --uncertain mass=uniform:0.5:2 --uncertain delay=uniform:0.01:0.3\n  naive-control montecarlo studies/uncertain-mass-delay.toml --samples 100000 --shard 3/8 > part-3.jsonl\n  naive-control merge all.jsonl part-*.jsonl\n  naive-control montecarlo --samples 1000 --uncertain mass=uniform:0.5:2 --sample 17"
    )]
    Montecarlo(MonteCarloArgs),
    /// Worst case: search the box of the uncertain keys' ranges for the point where each
    /// controller settles slowest or some initial condition fails (the tuner's search turned
    /// around), then simulate that point again in full. Prints the point, its NAST, the runs
    /// that fail there and the command that simulates it again.
    #[command(
        name = "worst-case",
        after_help = "The box is each uncertain key's range (uniform:LO:HI, log-uniform:LO:HI searched in log, normal:MEAN:SD:LO:HI by its range).\n\nExample:\n  naive-control worst-case --controllers pd,homogeneous --uncertain mass=uniform:0.5:2 --uncertain delay=uniform:0.01:0.3\n  naive-control worst-case studies/uncertain-mass-delay.toml --budget 500 --format json\n  naive-control worst-case --controllers pd --uncertain mass=uniform:0.5:2 --at mass=2"
    )]
    WorstCase(WorstCaseArgs),
    /// Put the parts of a sharded sweep, study file or Monte Carlo (`--shard I/N`) together into
    /// OUT: the same bytes as the unsharded run.
    #[command(
        after_help = "Example:\n  naive-control merge all.jsonl part-0.jsonl part-1.jsonl part-2.jsonl"
    )]
    Merge(MergeArgs),
    /// Simulate one trajectory and print t, q1, q2, controller states, u and the applied u.
    #[command(
        after_help = "Example:\n  naive-control simulate --controller trap-door --q1 5 --q2 0 --svg trap-door.svg > run.csv"
    )]
    Simulate(SimulateArgs),
    /// Tune a controller for the fastest worst-case settling (the paper's objective, NAST),
    /// with the same search and budget for every controller.
    #[command(
        after_help = "The search: a particle swarm over each parameter's search range (see `list`), then a\nNelder–Mead polish from the best point; runs that do not settle score as bad values.\nThe reported NAST is re-simulated by exactly what `nominal --set …` runs.\n\nA controller of a study file (--study) is tuned the same way, from its parameters in the\nfile and with the file's [simulation] settings; a law given by matrices over the entries\nits tune table names.\n\nExample:\n  naive-control tune --controller pd --seed 1 --format json\n  naive-control tune --controller homogeneous --params k1,k2 --budget 150\n  naive-control tune --controller pd --objective robust\n  naive-control tune --controller csmc --objective integrator   # k_I for Table 3\n  naive-control tune --controller homogeneous-3 --max-chattering 10\n  naive-control tune --all --out report\n  naive-control tune --study studies/lead-vs-pd.toml --controller lead --budget 100"
    )]
    Tune(TuneArgs),
    /// Reproduce the paper into a folder: Tables 1–3 (ours next to the paper's), Figs. 1–14
    /// and the tuning report.
    #[command(
        after_help = "The report is built in a staging folder beside DIR and swapped in whole at the end: DIR\nholds the complete old report or the complete new one, even after a failure or a kill.\n\nExample:\n  naive-control reproduce --out report\n  naive-control reproduce --out quick --horizon 20 --dt 0.01 --tune-budget 30 --margin-tol 0.1   # a rough report in seconds"
    )]
    Reproduce(ReproduceArgs),
    /// Report a study file into a folder: the page `reproduce` writes, for the file's
    /// controllers, plant and conditions (nominal table and portraits, the sweep's figure,
    /// margins, the Monte Carlo and worst case of an [uncertain] box, tunings, provenance).
    #[command(
        after_help = "What the report holds beyond the study is set in the file's [report] table:
  margins = [\"mass\", \"delay\", \"plant.a[2][2]\"]   # tests and condition keys (default: every test that applies)
  tune = [\"filtered-pd\"]                          # controllers to tune (default: none)
  samples = 100                                   # Monte Carlo samples of an [uncertain] box
  worst_case = true                               # search the box's worst point
  title = \"My controllers\"\n\nThe report is built in a staging folder beside DIR and swapped in whole at the end.\n\nExample:\n  naive-control report studies/mass-delay.toml --out mass-delay-report\n  naive-control report studies/uncertain-mass-delay.toml --samples 20 --margin-tol 0.1 --dry-run"
    )]
    Report(ReportArgs),
}

/// The arguments of `list`.
#[derive(Debug, Args)]
pub struct ListArgs {
    /// output format (default: table on a terminal, json otherwise)
    #[arg(long, value_enum)]
    pub format: Option<ListFormat>,
}

/// The arguments of `nominal`.
#[derive(Debug, Args)]
pub struct NominalArgs {
    /// which controllers and how
    #[command(flatten)]
    pub selection: Selection,
    /// the plant
    #[command(flatten)]
    pub plant: PlantOption,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
    /// simulate both runs of every mirror pair of initial conditions instead of mirroring
    /// one (same results, twice the runs: to verify the shortcut or to time equal work)
    #[arg(long)]
    pub no_mirror: bool,
    /// output format (default: table on a terminal, json otherwise)
    #[arg(long, value_enum)]
    pub format: Option<StudyFormat>,
}

/// The arguments of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// the test id
    #[arg(value_parser = test_id)]
    pub test: TestId,
    /// which controllers and how
    #[command(flatten)]
    pub selection: Selection,
    /// the plant
    #[command(flatten)]
    pub plant: PlantOption,
    /// grid values replacing the default grid, comma separated
    // `std::vec::Vec`, not `Vec`: one value holding the whole list, not one per occurrence
    #[arg(long, value_name = "V1,V2,...", allow_hyphen_values = true, value_parser = number_list)]
    pub values: Option<std::vec::Vec<f64>>,
    /// appendage masses m0 for the appendage test (default: 0.2,0.5)
    #[arg(long, value_name = "M1,M2,...", allow_hyphen_values = true, value_parser = number_list)]
    pub m0: Option<std::vec::Vec<f64>>,
    /// base seed of the measurement-noise streams, for the noise test (default: 0)
    #[arg(long, allow_hyphen_values = true, value_parser = seed)]
    pub seed: Option<u64>,
    /// frequency of the sinusoidal disturbance or reference, Hz, for disturbance-sine and
    /// command-sine (default: 0.1)
    #[arg(long, allow_hyphen_values = true, value_parser = finite)]
    pub frequency: Option<f64>,
    /// amplitude of the command tests' reference, for command-step and command-sine
    /// (default: 1)
    #[arg(long, allow_hyphen_values = true, value_parser = finite)]
    pub amplitude: Option<f64>,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
    /// run only shard I of N: the points (controller × condition) split into N consecutive
    /// blocks; the part is printed as JSON, and `merge` puts the parts together, byte for
    /// byte the unsharded JSON
    #[arg(long, value_name = "I/N", value_parser = shard)]
    pub shard: Option<(u64, u64)>,
    /// simulate both runs of every mirror pair of initial conditions instead of mirroring
    /// one (same results, twice the runs: to verify the shortcut or to time equal work)
    #[arg(long)]
    pub no_mirror: bool,
    /// output format (default: table on a terminal, json otherwise)
    #[arg(long, value_enum)]
    pub format: Option<StudyFormat>,
}

/// The arguments of `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// the study file
    pub file: PathBuf,
    /// parameter override NAME.PARAM=VALUE of a controller of the file: a built-in one by
    /// its id (pd.k1=2), a law given by matrices by its name and an entry
    /// (filtered-pd.d[0][1]=-1.5) (repeatable)
    #[arg(long = "set", value_name = "NAME.PARAM=VALUE")]
    pub set: Vec<String>,
    /// draw the figures into this folder (created if missing; its parent must exist; files
    /// in it are replaced one by one, whole): phase portraits without a sweep, NAST against
    /// a swept key, a heat map of NAST over two (default with [output] figures = true:
    /// FILE's name without .toml, followed by -figures, in the current folder)
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// run only shard I of N: the points (controller × condition) split into N consecutive
    /// blocks; the part is printed as JSON, and `merge` puts the parts together, byte for
    /// byte the unsharded JSON
    #[arg(long, value_name = "I/N", value_parser = shard, conflicts_with = "figures")]
    pub shard: Option<(u64, u64)>,
    /// the work limits
    #[command(flatten)]
    pub limits: LimitOptions,
    /// simulate both runs of every mirror pair of initial conditions
    #[arg(long)]
    pub no_mirror: bool,
    /// output format, overriding the file's [output] format (default: the file's, else
    /// table on a terminal and json otherwise)
    #[arg(long, value_enum)]
    pub format: Option<StudyFormat>,
}

/// The arguments of `margins`.
#[derive(Debug, Args)]
pub struct MarginsArgs {
    /// which controllers and how
    #[command(flatten)]
    pub selection: Selection,
    /// the plant
    #[command(flatten)]
    pub plant: PlantOption,
    /// the tests, comma separated (the default, every test with a margin, is named from the
    /// library's rows)
    #[arg(long, value_name = "T1,T2,...", help = margins_tests_help())]
    pub tests: Option<String>,
    /// appendage masses m0 of the appendage test's margins (default: 0.2,0.5)
    #[arg(long, value_name = "M1,M2,...", allow_hyphen_values = true, value_parser = number_list)]
    pub m0: Option<std::vec::Vec<f64>>,
    /// bisection tolerance, relative to the margin (the absolute floor is 1e-3, or a tenth
    /// of the first probe's distance from the nominal where that is smaller)
    #[arg(long, default_value = "0.01", allow_hyphen_values = true, value_parser = finite)]
    pub tol: f64,
    /// base seed of the noise test's streams (run i of the initial conditions draws
    /// stream i; default: 0); only the noise test takes it
    #[arg(long, allow_hyphen_values = true, value_parser = seed)]
    pub seed: Option<u64>,
    /// the controllers, initial conditions and [simulation] settings of this study file
    /// (which must have no [condition] or [sweep]: margins start from the nominal plant);
    /// --set items are then NAME.PARAM=VALUE of the file's controllers
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with_all = ["controllers", "config", "integrator", "plant", "dt", "horizon", "full_horizon", "file"]
    )]
    pub study: Option<PathBuf>,
    /// a study file, as --study FILE
    #[arg(
        value_name = "FILE",
        conflicts_with_all = ["controllers", "config", "integrator", "plant", "dt", "horizon", "full_horizon"]
    )]
    pub file: Option<PathBuf>,
    /// search this condition key instead of the tests (repeatable): a plant's matrix entry
    /// such as 'plant.a[2][2]', or any numeric key such as delay; each is bracketed from its
    /// nominal value (the study file's [condition], its plant's entry, else the key's unset
    /// value) down and up within its allowed values, then bisected; a study file may then
    /// have a [condition], the searches' start
    #[arg(
        long = "key",
        value_name = "KEY",
        conflicts_with_all = ["tests", "m0", "seed"]
    )]
    pub keys: Vec<String>,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
    /// output format (default: table on a terminal, json otherwise)
    #[arg(long, value_enum)]
    pub format: Option<MarginsFormat>,
}

/// The arguments of `montecarlo`.
#[derive(Debug, Args)]
pub struct MonteCarloArgs {
    /// a study file with an [uncertain] table: its controllers, initial conditions,
    /// [simulation] and [condition] (then --set items are NAME.PARAM=VALUE of its
    /// controllers)
    #[arg(conflicts_with_all = ["controllers", "config", "integrator", "plant", "uncertain", "dt", "horizon", "full_horizon"])]
    pub file: Option<PathBuf>,
    /// how many samples
    #[arg(long, allow_hyphen_values = true, value_parser = positive_integer)]
    pub samples: u64,
    /// the seed of the hypercube and of the samples' noise
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = seed)]
    pub seed: u64,
    /// an uncertain key and its distribution, KEY=DISTRIBUTION (repeatable), e.g.
    /// mass=uniform:0.5:2 or noise.sigma=normal:0.01:0.005:0:0.05
    #[arg(long = "uncertain", value_name = "KEY=DIST")]
    pub uncertain: Vec<String>,
    /// which controllers and how
    #[command(flatten)]
    pub selection: Selection,
    /// the plant
    #[command(flatten)]
    pub plant: PlantOption,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
    /// run only shard I of N (samples split into N consecutive blocks); `merge` puts the
    /// parts together, bit for bit the unsharded output
    #[arg(long, value_name = "I/N", value_parser = shard, conflicts_with = "sample")]
    pub shard: Option<(u64, u64)>,
    /// run only sample K (the summary's command for the worst sample) and print its line
    #[arg(long, value_name = "K", allow_hyphen_values = true, value_parser = seed)]
    pub sample: Option<u64>,
}

/// The arguments of `worst-case`.
#[derive(Debug, Args)]
pub struct WorstCaseArgs {
    /// a study file with an [uncertain] table: its controllers, initial conditions,
    /// [simulation] and [condition] (then --set items are NAME.PARAM=VALUE of its
    /// controllers)
    #[arg(conflicts_with_all = ["controllers", "config", "integrator", "plant", "uncertain", "dt", "horizon", "full_horizon"])]
    pub file: Option<PathBuf>,
    /// an uncertain key and its range, KEY=DISTRIBUTION (repeatable), e.g.
    /// mass=uniform:0.5:2
    #[arg(long = "uncertain", value_name = "KEY=DIST")]
    pub uncertain: Vec<String>,
    /// points evaluated per controller (default: 300); not with --at, which searches
    /// nothing
    #[arg(long, allow_hyphen_values = true, value_parser = evaluations)]
    pub budget: Option<usize>,
    /// seed of the search (default: 0); not with --at, which searches nothing
    #[arg(long, allow_hyphen_values = true, value_parser = seed)]
    pub seed: Option<u64>,
    /// simulate this point instead of searching, KEY=VALUE for every uncertain key
    /// (repeatable; the command printed for each worst point)
    #[arg(long = "at", value_name = "KEY=VALUE")]
    pub at: Vec<String>,
    /// which controllers and how
    #[command(flatten)]
    pub selection: Selection,
    /// the plant
    #[command(flatten)]
    pub plant: PlantOption,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
    /// output format (default: table on a terminal, json otherwise)
    #[arg(long, value_enum)]
    pub format: Option<WorstCaseFormat>,
}

/// The arguments of `merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// the merged output (its folder must exist; replaced whole)
    pub out: PathBuf,
    /// the parts, in any order
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
}

/// The arguments of `simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// controller id (see `naive-control list`)
    #[arg(long)]
    pub controller: String,
    /// initial position q1(0)
    #[arg(long, allow_hyphen_values = true, value_parser = finite)]
    pub q1: f64,
    /// initial velocity q2(0)
    #[arg(long, allow_hyphen_values = true, value_parser = finite)]
    pub q2: f64,
    /// parameter override ID.PARAM=VALUE (repeatable), e.g. pd.k1=1.2
    #[arg(long = "set", value_name = "ID.PARAM=VALUE")]
    pub set: Vec<String>,
    /// TOML file of parameter overrides ([pd] k1 = 1.2 …); --set wins over it
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
    /// keep every N-th integration step in the output (CSV rows are written as the run
    /// goes; JSON holds them until the end)
    #[arg(long, default_value = "10", allow_hyphen_values = true, value_parser = positive_integer)]
    pub every: u64,
    /// output format
    #[arg(long, value_enum, default_value_t = TrajectoryFormat::Csv)]
    pub format: TrajectoryFormat,
    /// also draw the time histories to this SVG file (its folder must exist; the file is
    /// replaced whole, and a link at its path is replaced, not followed)
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// also write one web page of the run to this file: what ran, how it ended, and its
    /// state, input and phase portrait as charts (its folder must exist; replaced whole)
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
}

/// The arguments of `tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// controller id (see `naive-control list`), or with --study the id or name of a
    /// controller of the file
    #[arg(long, required_unless_present = "all", conflicts_with = "all")]
    pub controller: Option<String>,
    /// tune a controller of this study file, with the file's run settings; --set items are
    /// then NAME.PARAM=VALUE of the file's controllers
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with_all = ["all", "config", "out", "plant", "dt", "horizon", "full_horizon"]
    )]
    pub study: Option<PathBuf>,
    /// the plant
    #[command(flatten)]
    pub plant: PlantOption,
    /// tune every controller and write tuning.md / tuning.json into --out
    #[arg(long)]
    pub all: bool,
    /// the parameters to tune, comma separated (default: every tunable one; the mass
    /// model m and u_max stay fixed)
    #[arg(long, value_name = "P1,P2,...")]
    pub params: Option<String>,
    /// objective evaluations per controller (default 300; 40 with --objective integrator)
    #[arg(long, allow_hyphen_values = true, value_parser = evaluations)]
    pub budget: Option<usize>,
    /// seed of the search
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = seed)]
    pub seed: u64,
    /// nominal: worst AST over the 20 initial conditions (NAST); robust: also under mass
    /// 0.5 and 2, delay 0.1 s and the appendage m0 = 0.2, k = 4; integrator: the gain k_I
    /// of the ad hoc integrator (Fig. 9), for the disturbance steps, from --integrator
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Nominal)]
    pub objective: ObjectiveArg,
    /// the largest chattering rate a candidate may have (sign changes of the applied
    /// command per second over the nominal runs, as `nominal` reports it); faster ones
    /// score worse than any within it
    #[arg(long, value_name = "RATE", allow_hyphen_values = true, value_parser = finite)]
    pub max_chattering: Option<f64>,
    /// the starting gain k_I of --objective integrator (default 0.05, the gain Table 3 once
    /// gave every law)
    #[arg(long, value_name = "KI", allow_hyphen_values = true, value_parser = finite)]
    pub integrator: Option<f64>,
    /// starting-point override ID.PARAM=VALUE (repeatable); fixed parameters keep it
    #[arg(long = "set", value_name = "ID.PARAM=VALUE")]
    pub set: Vec<String>,
    /// TOML file of parameter overrides; --set wins over it
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// output folder of --all: tuning.md and tuning.json are replaced in it (created if
    /// missing; its parent must exist; default: report)
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
    /// output format (default: table on a terminal, json otherwise)
    #[arg(long, value_enum)]
    pub format: Option<ListFormat>,
}

/// The arguments of `reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// output folder, replaced whole at the end (created if missing; its parent must exist);
    /// if it exists it must be empty, a previous report or what `tune --all` wrote
    #[arg(long, default_value = "report", value_name = "DIR")]
    pub out: PathBuf,
    /// objective evaluations per controller in the tuning section (fewer: a quicker,
    /// rougher tuning report)
    #[arg(long, default_value = "300", value_name = "N", allow_hyphen_values = true, value_parser = evaluations)]
    pub tune_budget: usize,
    /// bisection tolerance of the margins section, relative to the margin (larger: a
    /// quicker, rougher margins table)
    #[arg(long, default_value = "0.01", value_name = "TOL", allow_hyphen_values = true, value_parser = finite)]
    pub margin_tol: f64,
    /// step and horizon
    #[command(flatten)]
    pub run: RunOptions,
}

/// The arguments of `report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// the study file
    pub file: PathBuf,
    /// output folder, replaced whole at the end (created if missing; its parent must exist);
    /// if it exists it must be empty or a previous report (default: FILE's name without
    /// .toml, followed by -report, in the current folder)
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// parameter override NAME.PARAM=VALUE of a controller of the file, or a condition key
    /// (repeatable)
    #[arg(long = "set", value_name = "NAME.PARAM=VALUE")]
    pub set: Vec<String>,
    /// bisection tolerance of the margins, relative to the margin (larger: quicker, rougher)
    #[arg(long, default_value = "0.01", value_name = "TOL", allow_hyphen_values = true, value_parser = finite)]
    pub margin_tol: f64,
    /// objective evaluations per controller the file's [report] tune names
    #[arg(long, default_value = "300", value_name = "N", allow_hyphen_values = true, value_parser = evaluations)]
    pub tune_budget: usize,
    /// Monte Carlo samples of the file's [uncertain] box (default: its [report] samples, else
    /// 100)
    #[arg(long, value_name = "N", value_parser = positive_integer)]
    pub samples: Option<u64>,
    /// the work limits
    #[command(flatten)]
    pub limits: LimitOptions,
}

/// Which controllers, with which parameters.
#[derive(Debug, Args)]
pub struct Selection {
    /// comma-separated controller ids (default: all thirteen for `nominal`; for `sweep` the
    /// eleven that stabilise the nominal plant, as in the paper)
    #[arg(long, value_name = "ID,ID,...")]
    pub controllers: Option<String>,
    /// parameter override ID.PARAM=VALUE (repeatable), e.g. pd.k1=1.2
    #[arg(long = "set", value_name = "ID.PARAM=VALUE")]
    pub set: Vec<String>,
    /// TOML file of parameter overrides ([pd] k1 = 1.2 …); --set wins over it
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// wrap every selected controller in the ad hoc integrator of Fig. 9 with gain KI ≥ 0:
    /// u = u_law − KI·∫(q1 − r) dt
    #[arg(long, value_name = "KI", allow_hyphen_values = true, value_parser = finite)]
    pub integrator: Option<f64>,
}

/// The plant of a job given by flags.
#[derive(Debug, Args)]
pub struct PlantOption {
    /// run on this plant, by the name a program built on the naive_control_cli library
    /// registered it under (default: the paper's double integrator)
    #[arg(long, value_name = "NAME")]
    pub plant: Option<String>,
}

/// Integration settings.
#[derive(Debug, Args)]
pub struct RunOptions {
    /// RK4 step in seconds
    #[arg(long, default_value = "0.001", allow_hyphen_values = true, value_parser = finite)]
    pub dt: f64,
    /// simulated time in seconds
    #[arg(long, default_value = "200", allow_hyphen_values = true, value_parser = finite)]
    pub horizon: f64,
    /// simulate every run to the horizon (no early stop once settled)
    #[arg(long)]
    pub full_horizon: bool,
    /// the work limits
    #[command(flatten)]
    pub limits: LimitOptions,
}

/// Bounds on the work a command may start.
#[derive(Debug, Clone, Copy, Args)]
pub struct LimitOptions {
    /// refuse work estimated above this many RK4 steps (every run counted to the horizon;
    /// the default is about an hour on two cores)
    #[arg(
        long,
        value_name = "STEPS",
        default_value = "1e11",
        allow_hyphen_values = true,
        value_parser = positive
    )]
    pub max_steps: f64,
    /// refuse work whose runs would hold more than this much memory at once, GiB
    #[arg(
        long,
        value_name = "GIB",
        default_value = "8",
        allow_hyphen_values = true,
        value_parser = positive
    )]
    pub max_memory: f64,
    /// check every argument and print the work estimate, then stop without running
    #[arg(long)]
    pub dry_run: bool,
}

/// Formats of `list`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ListFormat {
    /// aligned text
    Table,
    /// one JSON document
    Json,
}

/// Formats of a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StudyFormat {
    /// aligned text
    Table,
    /// one JSON document (conventions §6.3)
    Json,
    /// one row per run
    Csv,
}

/// Formats of `margins`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MarginsFormat {
    /// aligned text: the margins
    Table,
    /// one JSON document (conventions §8.1)
    Json,
    /// the margins with the NAST at 90 % of each, as in margins.md
    Markdown,
}

/// Formats of `worst-case`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WorstCaseFormat {
    /// aligned text: each controller's worst point and the command that simulates it again
    Table,
    /// one JSON document (conventions §8.4)
    Json,
}

/// Formats of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TrajectoryFormat {
    /// one row per sample
    Csv,
    /// one JSON document
    Json,
}

/// The tuner's objectives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ObjectiveArg {
    /// worst AST over the 20 initial conditions on the nominal plant
    Nominal,
    /// worst AST over the nominal plant and four off-nominal conditions
    Robust,
    /// the ad hoc integrator's gain k_I (Fig. 9) alone, not the law's parameters: the worst
    /// steady-state error over the disturbance steps, every nominal run still settling
    Integrator,
}

/// A test id; a wrong one is refused with the library's message, which [`crate::refusal`]
/// prints as it is.
pub fn test_id(text: &str) -> Result<TestId, ConfigError> {
    text.parse()
}

/// A finite number (surrounding blanks allowed).
pub fn finite(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| "not a number".to_string())?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err("not a finite number".into())
    }
}

/// A finite number greater than 0.
pub fn positive(text: &str) -> Result<f64, String> {
    let value = finite(text)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err("not greater than 0".into())
    }
}

/// An integer of at least 1.
pub fn positive_integer(text: &str) -> Result<u64, String> {
    text.trim()
        .parse()
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| "not an integer ≥ 1".into())
}

/// A number of evaluations: an integer, from 0 (the library judges whether it is enough).
pub fn evaluations(text: &str) -> Result<usize, String> {
    text.trim().parse().map_err(|_| "not an integer ≥ 0".into())
}

/// A seed: any integer that fits in 64 bits, from 0.
pub fn seed(text: &str) -> Result<u64, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("not an integer in [0, {}]", u64::MAX))
}

/// The most shards a run may be split into.
pub const MAX_SHARDS: u64 = 1_000_000;

/// A shard `I/N`: 0 ≤ I < N ≤ [`MAX_SHARDS`].
pub fn shard(text: &str) -> Result<(u64, u64), String> {
    let wrong = || format!("not I/N with 0 ≤ I < N ≤ {MAX_SHARDS} (e.g. 0/8)");
    let (i, n) = text.trim().split_once('/').ok_or_else(wrong)?;
    let (i, n): (u64, u64) = (
        i.trim().parse().map_err(|_| wrong())?,
        n.trim().parse().map_err(|_| wrong())?,
    );
    if n == 0 || i >= n || n > MAX_SHARDS {
        return Err(wrong());
    }
    Ok((i, n))
}

/// A comma-separated list of finite numbers, none of them empty.
pub fn number_list(text: &str) -> Result<Vec<f64>, String> {
    let items = list_items(Field::named("list"), text).map_err(|error| match error {
        ConfigError::Malformed { reason, .. } => reason,
        other => other.to_string(),
    })?;
    let count = items.len();
    items
        .into_iter()
        .enumerate()
        .map(|(k, item)| {
            finite(item).map_err(|reason| match count {
                1 => reason,
                _ => format!("item {} of {count}, '{item}', is {reason}", k + 1),
            })
        })
        .collect()
}

/// The ids of `tests`, comma separated.
fn test_names<'a>(tests: impl IntoIterator<Item = &'a TestId>) -> String {
    tests
        .into_iter()
        .map(|t| t.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// `sweep`'s summary: every test by its kind, from the test rows, so a new row is listed.
fn sweep_about() -> String {
    let (command, disturbance): (Vec<&TestId>, Vec<&TestId>) = TestId::RESPONSE
        .iter()
        .partition(|t| t.spec().follows_a_command);
    format!(
        "Sweep a test over its grid: stabilization ({}), disturbance rejection ({}) or command \
         following ({})",
        test_names(TestId::ALL),
        test_names(disturbance),
        test_names(command)
    )
}

/// The help of `margins --tests`: the default is every test whose row has a margin.
fn margins_tests_help() -> String {
    let with_margins = TestId::ALL.iter().filter(|t| !t.margins().is_empty());
    format!(
        "the tests, comma separated (default: {})",
        test_names(with_margins)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_declarations_hold_together() {
        Cli::command().debug_assert();
    }

    #[test]
    fn values_are_parsed_and_judged() {
        assert_eq!(finite(" -2.5 "), Ok(-2.5));
        assert_eq!(finite("inf"), Err("not a finite number".into()));
        assert_eq!(finite(""), Err("not a number".into()));
        assert_eq!(positive("1e11"), Ok(1e11));
        assert!(positive("0").is_err() && positive("-5").is_err());
        assert_eq!(positive_integer("10"), Ok(10));
        for bad in ["0", "-1", "1.5", "many"] {
            assert!(positive_integer(bad).is_err(), "{bad}");
        }
        assert_eq!(evaluations("0"), Ok(0));
        assert!(evaluations("-1").is_err() && evaluations("many").is_err());
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
        assert!(seed("18446744073709551616").is_err() && seed("-3").is_err());
        assert_eq!(number_list("0.5, 2"), Ok(vec![0.5, 2.0]));
        assert_eq!(number_list("1,,2"), Err("item 2 of 3 is empty".into()));
        assert_eq!(number_list(""), Err("the list is empty".into()));
        assert_eq!(
            number_list("1,abc"),
            Err("item 2 of 2, 'abc', is not a number".into())
        );
        assert_eq!(number_list("nan"), Err("not a finite number".into()));
        assert_eq!(shard("3/8"), Ok((3, 8)));
        for bad in ["8/8", "0/0", "-1/3", "1", "a/b", "0/2000000"] {
            assert!(shard(bad).is_err(), "{bad}");
        }
    }
}
