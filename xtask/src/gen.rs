//! `cargo xtask gen`: generated *scale* problems — N mobile manipulators in
//! one room, each carrying its boxes across the room, most of them crossing
//! each other's paths — written as problem files in the format of
//! `docs/problem-format.md`.
//!
//! Fig. 1 has three robots; the scale experiment (`cargo xtask scale`) needs
//! the same kind of task for 2 to 10 robots, with a layout that grows with
//! the team so that a bigger team is a harder coordination problem, not a
//! more cramped one. The layout, for N robots in K = ⌈N/2⌉ *columns*
//! 2.4 m apart along x:
//!
//! - one room, inside 9 m deep (y −4.5…4.5) and (K − 1) · 2.4 + 3.2 m wide,
//!   walls 1 m high and 0.2 m thick as in Fig. 1;
//! - K tables along the south wall and K along the north wall, one per
//!   column, 0.4 × 0.4 m with tops at z = 0.6 (Fig. 1's tables), 0.4 m from
//!   the wall (too narrow a gap for a 0.6 m base, so robots reach them from
//!   the room, as in Fig. 1);
//! - ⌈K/2⌉ shelves 0.8 × 0.2 m, tops at z = 0.6, on the room's centre line
//!   (y = 0) at columns 1, 3, 5, … (those of tables s1, s3, …);
//! - r1, r3, r5, … start in front of south tables s1, s2, s3, … and carry
//!   their boxes to the north table one column east (n2, n3, …; the last one
//!   wraps round to n1); r2, r4, … start in front of north tables n1, n2, …
//!   and carry theirs to the south table one column east. So each pair of
//!   neighbouring columns is crossed by an X of two robots' paths, the
//!   wrap-round robots cross the whole room, and most tables are one robot's
//!   source and another's destination (regions shared by two robots);
//! - about one robot in three (⌊N/3⌋ of them, chosen by the seed among the
//!   robots of the shelved columns, spread over the shelves) puts its last
//!   box on its column's shelf instead, and the robot of the same direction
//!   whose destination is that column carries it on, at the end of its
//!   sequence: ≺ says the box is on the shelf before that robot picks it up
//!   (Fig. 1's handover);
//! - M boxes (default 2N), Fig. 1's 0.07 × 0.05 × 0.15 m, dealt round-robin
//!   (box j to robot j mod N), standing upright on their robot's source table
//!   at its corner slots (0.1 m from its centre along x and y, ±1 cm), so at
//!   least 0.11 m apart and 0.055 m inside the table's edges; at most four
//!   per robot.
//!
//! The seed chooses only what does not change the difficulty's structure:
//! which robots hand over, which diagonal of its table a robot's boxes stand
//! on (and the jitter), and ±0.3 rad on the start yaws. Everything is plain
//! arithmetic on a SplitMix64 stream, so a (robots, objects, seed) triple
//! always gives the same file, byte for byte.
//!
//! Starts are 1.9 m from the centre line, facing the source table: clear of
//! the band where bases stand to reach a shelf (within 0.95 m of y = 0) and
//! of the tables' (beyond 2.85 m), 2.4 m apart along a row and 3.8 m across,
//! 1.8 m from the nearest table or shelf edge — what Fig. 1 does by starting
//! its robots in open floor away from the regions (Step 3 parks a finished
//! robot 1.5 m from the others' starts, so they must not crowd the regions
//! either). Base limits are the whole room less the base's half width.
//!
//! The robot model's path in the file is relative to the file's folder (the
//! format's rule), so a problem written anywhere finds
//! `fixtures/robots/mobile_panda.urdf`.

use crate::workspace_root;
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

/// Distance (m) between table columns along x: two tables' approach areas
/// (bases up to 0.85 m from a target) do not overlap, and two robots pass
/// side by side between neighbouring tables.
const SPACING: f64 = 2.4;
/// Inside of the side walls from the outermost column (m): room beside the
/// outer tables for a robot approaching them from the side.
const SIDE_MARGIN: f64 = 1.6;
/// Half the room's inside depth along y (m).
const HALF_DEPTH: f64 = 4.5;
/// Tables' and shelves' top (m), Fig. 1's.
const TOP: f64 = 0.6;
/// Half size of a table (m): 0.4 × 0.4 m like Fig. 1's.
const TABLE_HALF: f64 = 0.2;
/// Gap between a table and its wall (m), Fig. 1's: narrower than a base.
const TABLE_GAP: f64 = 0.4;
/// Half sizes of a shelf (m): 0.8 m along x, 0.2 m along y (Fig. 1's shelf, turned
/// so that robots reach it from the south and the north).
const SHELF_HALF: [f64; 2] = [0.4, 0.1];
/// Distance of the start rows from the centre line (m).
const START_Y: f64 = 1.9;
/// Half extents of a box (m), Fig. 1's.
const BOX_HALF: [f64; 3] = [0.035, 0.025, 0.075];
/// Offset of a box's slot from its table's centre, along x and y (m).
const SLOT: f64 = 0.1;
/// Jitter of a box's position in its slot (m).
const SLOT_JITTER: f64 = 0.01;
/// Jitter of a start yaw about facing the source table (rad).
const YAW_JITTER: f64 = 0.3;
/// Boxes per robot at most: one per corner slot of its source table.
const MAX_BOXES_PER_ROBOT: usize = 4;
/// Robots at most: the bundled model's base joints reach x within ±10 m,
/// and 18 robots (9 columns, starts at x = ±9.6 m) is the most whose starts
/// lie within (20 put r1 at x = −10.8 m, which the loader refuses).
pub(crate) const MAX_ROBOTS: usize = 18;
/// The wall height and half thickness (m), Fig. 1's.
const WALL_HALF_HEIGHT: f64 = 0.5;
const WALL_HALF_THICKNESS: f64 = 0.1;
/// Fig. 1's robot: model, tcp and home (carry) configuration.
const MODEL: &str = "fixtures/robots/mobile_panda.urdf";
const TCP_LINK: &str = "panda_tcp";
const HOME: &str = "(0.0, -0.43, 0.0, -0.3, 0.0, 2.34, 0.785)";

/// Options of `cargo xtask gen`.
#[derive(clap::Args, Debug)]
pub(crate) struct Args {
    /// Robots in the team (1–40).
    #[arg(long)]
    robots: usize,
    /// Boxes (default: two per robot; at least one and at most four per robot).
    #[arg(long)]
    objects: Option<usize>,
    /// Seed of the generator's choices (handovers, box slots, start yaws).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The problem file to write (its folder is created if needed).
    #[arg(long)]
    out: PathBuf,
    /// Write the goal (each box on the table its task plan leaves it on) instead of the task
    /// plan, for the task planner (`refine solve` plans it).
    #[arg(long)]
    goal: bool,
}

/// `cargo xtask gen`.
pub(crate) fn run(args: &Args) -> Result<(), String> {
    let spec = Spec {
        goal: args.goal,
        ..Spec::new(args.robots, args.objects, args.seed)?
    };
    let summary = write(&spec, &args.out)?;
    if spec.goal {
        println!(
            "{}: {} robots, {} objects, a goal (in place of a task plan of {} abstract actions and {} orderings)",
            args.out.display(),
            summary.robots,
            summary.objects,
            summary.actions,
            summary.orderings
        );
    } else {
        println!("{}: {summary}", args.out.display());
    }
    Ok(())
}

/// What to generate: team size, boxes, seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Spec {
    pub(crate) robots: usize,
    pub(crate) objects: usize,
    pub(crate) seed: u64,
    /// Write the goal instead of the task plan (`--goal`).
    pub(crate) goal: bool,
}

impl Spec {
    /// Checks the sizes; `objects` defaults to two per robot.
    pub(crate) fn new(robots: usize, objects: Option<usize>, seed: u64) -> Result<Self, String> {
        if !(1..=MAX_ROBOTS).contains(&robots) {
            return Err(format!("--robots {robots}: need 1 to {MAX_ROBOTS}"));
        }
        let objects = objects.unwrap_or(2 * robots);
        let most = MAX_BOXES_PER_ROBOT * robots;
        if !(robots..=most).contains(&objects) {
            return Err(format!(
                "--objects {objects}: need one to {MAX_BOXES_PER_ROBOT} per robot, \
                 {robots} to {most} for {robots} robots"
            ));
        }
        Ok(Self {
            robots,
            objects,
            seed,
            goal: false,
        })
    }

    /// The command that writes this problem to `out`.
    pub(crate) fn command(&self, out: &str) -> String {
        format!(
            "cargo xtask gen --robots {} --objects {} --seed {}{} --out {out}",
            self.robots,
            self.objects,
            self.seed,
            if self.goal { " --goal" } else { "" }
        )
    }
}

/// What a generated file holds, for the caller's messages and tables.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Summary {
    pub(crate) robots: usize,
    pub(crate) objects: usize,
    /// Abstract actions (transits and transfers) of all robots.
    pub(crate) actions: usize,
    /// ≺ orderings (one per handover).
    pub(crate) orderings: usize,
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} robots, {} objects, {} abstract actions, {} orderings",
            self.robots, self.objects, self.actions, self.orderings
        )
    }
}

/// Generates the problem and writes it to `out`, with the robot model's path
/// relative to `out`'s folder (as the format wants).
pub(crate) fn write(spec: &Spec, out: &Path) -> Result<Summary, String> {
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let dir = dir
        .canonicalize()
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    let root = workspace_root();
    let model = root.join(MODEL);
    let model = model
        .canonicalize()
        .map_err(|e| format!("the robot model {}: {e}", model.display()))?;
    let model = relative(&model, &dir);
    // The header names the command as it would be typed at the workspace root.
    let file_name = out.file_name().map(PathBuf::from).unwrap_or_default();
    let shown = dir.join(&file_name);
    let root = root.canonicalize().unwrap_or(root);
    let shown = shown.strip_prefix(&root).unwrap_or(&shown);
    let (text, summary) = text(spec, &model, &slashes(shown));
    std::fs::write(out, text).map_err(|e| format!("writing {}: {e}", out.display()))?;
    Ok(summary)
}

/// The problem file's text, with `model` as the robots' model path and
/// `shown` as the output path in the header's command.
fn text(spec: &Spec, model: &str, shown: &str) -> (String, Summary) {
    let layout = Layout::new(spec);
    (layout.render(spec, model, shown), layout.summary())
}

/// `path` relative to the folder `base` (both absolute and canonical): `..`
/// up to their common ancestor, then down. Written with `/`, as RON strings
/// in the fixtures are.
fn relative(path: &Path, base: &Path) -> String {
    let p: Vec<Component<'_>> = path.components().collect();
    let b: Vec<Component<'_>> = base.components().collect();
    let common = p.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        // No common ancestor (another drive): only an absolute path works.
        return slashes(path);
    }
    let mut parts: Vec<String> = vec!["..".into(); b.len() - common];
    parts.extend(
        p[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}

fn slashes(p: &Path) -> String {
    p.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
        .replace("//", "/")
}

/// SplitMix64 (Steele, Lea, Flood 2014): a whole, well-mixed 64-bit stream
/// from any seed in four lines, so the generator needs no crate.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−a, a].
    fn within(&mut self, a: f64) -> f64 {
        a * (2.0 * self.unit() - 1.0)
    }

    /// Uniform in 0..n (n ≥ 1); the modulo bias is nil for the small n used here.
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A fixed box-shaped object.
#[derive(Clone, Debug)]
struct Block {
    name: String,
    half: [f64; 3],
    at: [f64; 3],
}

/// A region on the top of a table or shelf (the whole top).
#[derive(Clone, Debug)]
struct Area {
    name: String,
    /// Index into `Layout::fixed`.
    on: usize,
}

#[derive(Clone, Debug)]
struct Robot {
    name: String,
    start: [f64; 3],
    /// Indices into `Layout::regions`.
    source: usize,
    destination: usize,
    northbound: bool,
}

#[derive(Clone, Debug)]
struct Item {
    name: String,
    at: [f64; 3],
    /// Index into `Layout::regions`.
    region: usize,
}

/// One abstract action: the object, the region it starts from (none for a
/// robot's first action) and the one it ends in.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Action {
    Transit {
        object: usize,
        from: Option<usize>,
        to: usize,
    },
    Transfer {
        object: usize,
        from: usize,
        to: usize,
    },
}

/// A handover: `giver` puts `object` on `shelf` (its action `put`), `taker`
/// picks it up there (its action `pick`) and carries it to its destination.
#[derive(Clone, Copy, Debug)]
struct Handover {
    giver: usize,
    taker: usize,
    object: usize,
    put: usize,
    pick: usize,
}

/// The generated world and task plan, before it is written out.
#[derive(Clone, Debug)]
struct Layout {
    name: String,
    /// Half the room's inside width and depth (m).
    half: [f64; 2],
    /// Walls first (4), then the tables (south, north), then the shelves.
    fixed: Vec<Block>,
    walls: usize,
    /// Table columns along each wall.
    columns: usize,
    /// The tables' regions, south row then north row.
    tables: Vec<usize>,
    shelves: Vec<usize>,
    regions: Vec<Area>,
    robots: Vec<Robot>,
    items: Vec<Item>,
    sequences: Vec<Vec<Action>>,
    handovers: Vec<Handover>,
}

/// x of column k of K.
fn column_x(k: usize, columns: usize) -> f64 {
    (k as f64 - (columns as f64 - 1.0) / 2.0) * SPACING
}

impl Layout {
    fn new(spec: &Spec) -> Self {
        let n = spec.robots;
        let columns = n.div_ceil(2);
        let half = [
            (columns as f64 - 1.0) / 2.0 * SPACING + SIDE_MARGIN,
            HALF_DEPTH,
        ];
        let mut rng = Stream(spec.seed);
        let mut name = format!("scale{n}");
        if spec.objects != 2 * n {
            let _ = write!(name, "-m{}", spec.objects);
        }
        if spec.seed != 1 {
            let _ = write!(name, "-s{}", spec.seed);
        }

        let (hx, hy) = (half[0], half[1]);
        let (t, h) = (WALL_HALF_THICKNESS, WALL_HALF_HEIGHT);
        let mut fixed = vec![
            Block {
                name: "wall_north".into(),
                half: [hx + 2.0 * t, t, h],
                at: [0.0, hy + t, h],
            },
            Block {
                name: "wall_south".into(),
                half: [hx + 2.0 * t, t, h],
                at: [0.0, -hy - t, h],
            },
            Block {
                name: "wall_east".into(),
                half: [t, hy, h],
                at: [hx + t, 0.0, h],
            },
            Block {
                name: "wall_west".into(),
                half: [t, hy, h],
                at: [-hx - t, 0.0, h],
            },
        ];
        let walls = fixed.len();
        let table_y = hy - TABLE_GAP - TABLE_HALF;
        let mut regions = Vec::new();
        let row = |side: &str, y: f64, fixed: &mut Vec<Block>, regions: &mut Vec<Area>| {
            (0..columns)
                .map(|k| {
                    fixed.push(Block {
                        name: format!("table_{side}{}", k + 1),
                        half: [TABLE_HALF, TABLE_HALF, TOP / 2.0],
                        at: [column_x(k, columns), y, TOP / 2.0],
                    });
                    regions.push(Area {
                        name: format!("{side}{}", k + 1),
                        on: fixed.len() - 1,
                    });
                    regions.len() - 1
                })
                .collect::<Vec<usize>>()
        };
        let tables_south = row("s", -table_y, &mut fixed, &mut regions);
        let tables_north = row("n", table_y, &mut fixed, &mut regions);
        // Shelves at every other column (1, 3, …): off the diagonals'
        // crossing points (halfway between columns), on the straight line a
        // handover takes from its column's table.
        let mut shelves = Vec::new();
        let mut shelf_of_column = vec![None; columns];
        for k in (0..columns).step_by(2) {
            fixed.push(Block {
                name: format!("shelf{}", k / 2 + 1),
                half: [SHELF_HALF[0], SHELF_HALF[1], TOP / 2.0],
                at: [column_x(k, columns), 0.0, TOP / 2.0],
            });
            regions.push(Area {
                name: format!("w{}", k / 2 + 1),
                on: fixed.len() - 1,
            });
            shelves.push(regions.len() - 1);
            shelf_of_column[k] = Some(regions.len() - 1);
        }

        let robots: Vec<Robot> = (0..n)
            .map(|i| {
                let (k, northbound) = (i / 2, i % 2 == 0);
                let next = (k + 1) % columns;
                let (source, destination, y, facing) = if northbound {
                    (tables_south[k], tables_north[next], -START_Y, -1.0)
                } else {
                    (tables_north[k], tables_south[next], START_Y, 1.0)
                };
                let yaw = facing * std::f64::consts::FRAC_PI_2 + rng.within(YAW_JITTER);
                Robot {
                    name: format!("r{}", i + 1),
                    start: [column_x(k, columns), y, yaw],
                    source,
                    destination,
                    northbound,
                }
            })
            .collect();

        // Boxes, round-robin, on the source tables' corner slots: a diagonal
        // first (the seed picks which), then the other.
        let mut boxes_of: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut items = Vec::with_capacity(spec.objects);
        let diagonal: Vec<bool> = (0..n).map(|_| rng.below(2) == 1).collect();
        for j in 0..spec.objects {
            let owner = j % n;
            let slot = boxes_of[owner].len();
            let region = robots[owner].source;
            let table = &fixed[regions[region].on];
            let flip = if diagonal[owner] { -1.0 } else { 1.0 };
            let (sx, sy) = match slot {
                0 => (1.0, flip),
                1 => (-1.0, -flip),
                2 => (1.0, -flip),
                _ => (-1.0, flip),
            };
            let at = [
                table.at[0] + sx * SLOT + rng.within(SLOT_JITTER),
                table.at[1] + sy * SLOT + rng.within(SLOT_JITTER),
                TOP + BOX_HALF[2],
            ];
            items.push(Item {
                name: format!("m{}", j + 1),
                at,
                region,
            });
            boxes_of[owner].push(j);
        }

        // Handovers: ⌊N/3⌋ givers among the robots of shelved columns whose
        // column is some other robot's (same direction) destination, in an
        // order the seed shuffles; each taker takes at most one box.
        let mut candidates: Vec<(usize, usize)> = Vec::new();
        for (giver, g) in robots.iter().enumerate() {
            let k = giver / 2;
            if shelf_of_column[k].is_none() {
                continue;
            }
            let column_end = if g.northbound {
                tables_north[k]
            } else {
                tables_south[k]
            };
            let taker = robots.iter().enumerate().position(|(i, r)| {
                i != giver && r.northbound == g.northbound && r.destination == column_end
            });
            if let Some(taker) = taker {
                candidates.push((giver, taker));
            }
        }
        for i in (1..candidates.len()).rev() {
            let j = rng.below(i + 1);
            candidates.swap(i, j);
        }
        // Spread them over the shelves: each pick takes the first candidate
        // (in that order) whose shelf has the fewest handovers so far.
        let mut chosen: Vec<(usize, usize)> = Vec::new();
        let mut uses = vec![0usize; columns];
        while chosen.len() < n / 3 {
            let free =
                |&&(g, t): &&(usize, usize)| chosen.iter().all(|&(cg, ct)| ct != t && cg != g);
            let Some(fewest) = candidates
                .iter()
                .filter(free)
                .map(|&(g, _)| uses[g / 2])
                .min()
            else {
                break;
            };
            let Some(&pick) = candidates
                .iter()
                .filter(free)
                .find(|&&(g, _)| uses[g / 2] == fewest)
            else {
                break;
            };
            uses[pick.0 / 2] += 1;
            chosen.push(pick);
        }
        chosen.sort_unstable();

        // Sequences: each robot's own boxes in order (the handed-over one,
        // its last, to the shelf), then the box it takes over, if any.
        let mut sequences: Vec<Vec<Action>> = vec![Vec::new(); n];
        let mut handovers = Vec::new();
        let mut at: Vec<Option<usize>> = vec![None; n];
        let mut push_move =
            |r: usize, object: usize, from: usize, to: usize, seqs: &mut Vec<Vec<Action>>| {
                seqs[r].push(Action::Transit {
                    object,
                    from: at[r],
                    to: from,
                });
                seqs[r].push(Action::Transfer { object, from, to });
                at[r] = Some(to);
                seqs[r].len() - 1
            };
        let mut put = Vec::new();
        for (r, robot) in robots.iter().enumerate() {
            let giving = chosen.iter().find(|&&(g, _)| g == r);
            for (b, &object) in boxes_of[r].iter().enumerate() {
                let last = b + 1 == boxes_of[r].len();
                let to = match giving {
                    Some(_) if last => shelf_of_column[r / 2].unwrap_or(robot.destination),
                    _ => robot.destination,
                };
                let idx = push_move(r, object, robot.source, to, &mut sequences);
                if let (Some(&(_, taker)), true) = (giving, last) {
                    put.push((r, taker, object, to, idx));
                }
            }
        }
        for (giver, taker, object, shelf, put_idx) in put {
            let destination = robots[taker].destination;
            let idx = push_move(taker, object, shelf, destination, &mut sequences);
            handovers.push(Handover {
                giver,
                taker,
                object,
                put: put_idx,
                pick: idx - 1,
            });
        }
        Layout {
            name,
            half,
            fixed,
            walls,
            columns,
            tables: [tables_south, tables_north].concat(),
            shelves,
            regions,
            robots,
            items,
            sequences,
            handovers,
        }
    }

    fn summary(&self) -> Summary {
        Summary {
            robots: self.robots.len(),
            objects: self.items.len(),
            actions: self.sequences.iter().map(Vec::len).sum(),
            orderings: self.handovers.len(),
        }
    }

    /// The problem file's text.
    fn render(&self, spec: &Spec, model: &str, shown_path: &str) -> String {
        let mut s = String::new();
        let columns = self.columns;
        let [hx, hy] = self.half;
        let _ = writeln!(
            s,
            "// Generated scale problem: {} mobile manipulators carry {} boxes across one room.\n\
             // Regenerate with:\n\
             //     {}\n\
             // (xtask/src/gen.rs describes the layout; fixtures/README.md the committed ones.)\n\
             //\n\
             // Room inside x {}..{}, y {}..{}; {columns} tables 0.4 x 0.4 m (tops z = 0.6) along\n\
             // each of the south and north walls, {} shelves 0.8 x 0.2 m on the centre line y = 0.\n\
             // r1, r3, r5, ... carry their boxes from south tables s1, s2, s3, ... to the north\n\
             // table one column east (n2, n3, ...; the last wraps round to n1), r2, r4, ... from\n\
             // n1, n2, ... to the south table one column east, so paths cross; {} robots hand\n\
             // their last box over on a shelf. Format: docs/problem-format.md.",
            self.robots.len(),
            self.items.len(),
            spec.command(shown_path),
            num(-hx),
            num(hx),
            num(-hy),
            num(hy),
            self.shelves.len(),
            self.handovers.len(),
        );
        let name = if spec.goal {
            format!("{}_goal", self.name)
        } else {
            self.name.clone()
        };
        let _ = writeln!(s, "Problem(\n    name: \"{name}\",\n    robots: [");
        let limits = [hx - 0.3, hy - 0.3];
        for r in &self.robots {
            let _ = writeln!(
                s,
                "        Robot(\n\
                 \x20           name: \"{}\",\n\
                 \x20           model: \"{model}\",\n\
                 \x20           tcp_link: \"{TCP_LINK}\",\n\
                 \x20           home: {HOME},\n\
                 \x20           start: (base: ({}, {}, {})),\n\
                 \x20           base_limits: (x: ({}, {}), y: ({}, {})),\n\
                 \x20       ),",
                r.name,
                num(r.start[0]),
                num(r.start[1]),
                num(r.start[2]),
                num(-limits[0]),
                num(limits[0]),
                num(-limits[1]),
                num(limits[1]),
            );
        }
        s.push_str("    ],\n    fixed: [\n");
        s.push_str("        // Walls: 1 m high, 0.2 m thick, outside the room's inside faces.\n");
        for (i, f) in self.fixed.iter().enumerate() {
            if i == self.walls {
                s.push_str(
                    "        // Tables 0.4 x 0.4 m, tops at z = 0.6, 0.4 m from the south and north walls.\n",
                );
            }
            if self.shelves.first().map(|&w| self.regions[w].on) == Some(i) {
                s.push_str("        // Shelves 0.8 m along x, 0.2 m along y, tops at z = 0.6.\n");
            }
            let _ = writeln!(
                s,
                "        Fixed(name: \"{}\", shape: Box(half_extents: ({}, {}, {})), pose: (xyz: ({}, {}, {}))),",
                f.name,
                num(f.half[0]),
                num(f.half[1]),
                num(f.half[2]),
                num(f.at[0]),
                num(f.at[1]),
                num(f.at[2]),
            );
        }
        s.push_str("    ],\n    regions: [\n");
        let names = |ids: &[usize]| -> String {
            match (ids.first(), ids.last()) {
                (Some(&a), Some(&b)) if a != b => {
                    format!("{}..{}", self.regions[a].name, self.regions[b].name)
                }
                (Some(&a), _) => self.regions[a].name.clone(),
                _ => "none".into(),
            }
        };
        let (south, north) = self.tables.split_at(self.columns);
        let _ = writeln!(
            s,
            "        // Each the whole top of its table or shelf: {} south, {} north, {} shelves.",
            names(south),
            names(north),
            names(&self.shelves)
        );
        for a in &self.regions {
            let f = &self.fixed[a.on];
            let _ = writeln!(
                s,
                "        Region(name: \"{}\", on: \"{}\", frame: (xyz: (0.0, 0.0, {})), half_extents: ({}, {})),",
                a.name,
                f.name,
                num(f.half[2]),
                num(f.half[0]),
                num(f.half[1]),
            );
        }
        s.push_str("    ],\n    movable: [\n");
        s.push_str(
            "        // Boxes 0.07 x 0.05 x 0.15 m standing upright near their source table's corners.\n",
        );
        for m in &self.items {
            let _ = writeln!(
                s,
                "        Movable(name: \"{}\", shape: Box(half_extents: ({}, {}, {})), pose: (xyz: ({}, {}, {})), region: \"{}\"),",
                m.name,
                num(BOX_HALF[0]),
                num(BOX_HALF[1]),
                num(BOX_HALF[2]),
                num(m.at[0]),
                num(m.at[1]),
                num(m.at[2]),
                self.regions[m.region].name,
            );
        }
        if spec.goal {
            self.render_goal(&mut s);
            return s;
        }
        s.push_str("    ],\n    plan: (\n        sequences: [\n");
        for (r, seq) in self.robots.iter().zip(&self.sequences) {
            let took: Vec<&str> = self
                .handovers
                .iter()
                .filter(|h| self.robots[h.taker].name == r.name)
                .map(|h| self.items[h.object].name.as_str())
                .collect();
            let _ = writeln!(
                s,
                "            // {}: {}bound, {} to {}{}.",
                r.name,
                if r.northbound { "north" } else { "south" },
                self.regions[r.source].name,
                self.regions[r.destination].name,
                if took.is_empty() {
                    String::new()
                } else {
                    format!(", then {} from the shelf", took.join(", "))
                }
            );
            let _ = writeln!(s, "            (robot: \"{}\", actions: [", r.name);
            for a in seq {
                let region = |i: usize| self.regions[i].name.as_str();
                let line = match *a {
                    Action::Transit {
                        object,
                        from: None,
                        to,
                    } => format!(
                        "Transit(object: \"{}\", to: \"{}\")",
                        self.items[object].name,
                        region(to)
                    ),
                    Action::Transit {
                        object,
                        from: Some(from),
                        to,
                    } => format!(
                        "Transit(object: \"{}\", from: \"{}\", to: \"{}\")",
                        self.items[object].name,
                        region(from),
                        region(to)
                    ),
                    Action::Transfer { object, from, to } => format!(
                        "Transfer(object: \"{}\", from: \"{}\", to: \"{}\")",
                        self.items[object].name,
                        region(from),
                        region(to)
                    ),
                };
                let _ = writeln!(s, "                {line},");
            }
            s.push_str("            ]),\n");
        }
        s.push_str("        ],\n");
        if self.handovers.is_empty() {
            s.push_str("        orderings: [],\n");
        } else {
            s.push_str(
                "        // ≺ only says that each handed-over box is on its shelf before the taker picks it up.\n",
            );
            s.push_str("        orderings: [\n");
            for h in &self.handovers {
                let _ = writeln!(
                    s,
                    "            (before: (\"{}\", {}), after: (\"{}\", {})),",
                    self.robots[h.giver].name, h.put, self.robots[h.taker].name, h.pick
                );
            }
            s.push_str("        ],\n");
        }
        s.push_str("    ),\n)\n");
        s
    }
}

impl Layout {
    /// The goal section and the file's end: each box on the table the task plan would leave
    /// it on (its last transfer's region), so that the task planner faces the same task.
    fn render_goal(&self, s: &mut String) {
        s.push_str(
            "    ],\n    // The task plan is left to the task planner (crates/taskplan): each box must end\n    \
             // where `cargo xtask gen` without --goal has its robots carry it.\n    goal: (\n        objects: [\n",
        );
        for (i, item) in self.items.iter().enumerate() {
            // A box is moved once, or handed over: put on a shelf by one robot, carried on
            // by another. Its end is the one transfer that does not go to a shelf.
            let end = self
                .sequences
                .iter()
                .flatten()
                .find_map(|a| match *a {
                    Action::Transfer { object, to, .. }
                        if object == i && !self.shelves.contains(&to) =>
                    {
                        Some(to)
                    }
                    _ => None,
                })
                .unwrap_or(item.region);
            let _ = writeln!(
                s,
                "            (object: \"{}\", regions: [\"{}\"]),",
                item.name, self.regions[end].name
            );
        }
        s.push_str("        ],\n    ),\n)\n");
    }
}

/// A length or angle as the fixtures write them: at most four decimals, at
/// least one (RON reads `3` as an integer), no negative zero.
fn num(x: f64) -> String {
    let mut s = format!("{x:.4}");
    while s.ends_with('0') && !s.ends_with(".0") {
        s.pop();
    }
    if s == "-0.0" { "0.0".into() } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = crate::target_dir()
            .join("xtask-tests")
            .join(format!("gen-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        dir
    }

    fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    #[test]
    fn files_are_deterministic_and_load_with_the_expected_counts() {
        let dir = scratch("load");
        for n in [2, 6, 10] {
            let spec = Spec::new(n, None, 7).expect("spec");
            let (a, b) = (dir.join(format!("a{n}.ron")), dir.join(format!("b{n}.ron")));
            let summary = write(&spec, &a).expect("write a");
            write(&spec, &b).expect("write b");
            let (ta, tb) = (
                std::fs::read_to_string(&a).expect("a"),
                std::fs::read_to_string(&b).expect("b"),
            );
            // Only the file name in the header's command differs.
            assert_eq!(ta.replace(&format!("a{n}.ron"), &format!("b{n}.ron")), tb);
            let other = Spec::new(n, None, 8).expect("spec");
            write(&other, &b).expect("write other seed");
            assert_ne!(
                ta.replace(&format!("a{n}.ron"), "x"),
                std::fs::read_to_string(&b)
                    .expect("b")
                    .replace(&format!("b{n}.ron"), "x"),
                "another seed, another problem"
            );
            let p = hcsp_core::Problem::load(&a).unwrap_or_else(|e| panic!("{n} robots: {e}"));
            assert_eq!(p.robots.len(), n);
            assert_eq!(p.movable.len(), 2 * n);
            assert_eq!(summary.robots, n);
            assert_eq!(summary.objects, 2 * n);
            assert_eq!(summary.orderings, n / 3, "one handover per three robots");
            assert_eq!(p.plan.orderings().len(), n / 3);
            assert_eq!(summary.actions, 4 * n + 2 * (n / 3));
            // The model path resolves from the file's folder.
            assert!(
                p.robots[0].model.is_file(),
                "{}",
                p.robots[0].model.display()
            );
        }
        // Other box counts load too, within one to four per robot.
        for (n, m) in [(3, 3), (4, 13), (5, 20)] {
            let out = dir.join(format!("m{n}-{m}.ron"));
            let spec = Spec::new(n, Some(m), 1).expect("spec");
            write(&spec, &out).expect("write");
            let p = hcsp_core::Problem::load(&out).unwrap_or_else(|e| panic!("{n}/{m}: {e}"));
            assert_eq!((p.robots.len(), p.movable.len()), (n, m));
        }
        assert!(Spec::new(3, Some(13), 1).is_err());
        assert!(Spec::new(3, Some(2), 1).is_err());
        assert!(Spec::new(0, None, 1).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The largest team loads with the robot model (its base limits decide
    /// the room's width); one more robot is refused by gen itself.
    #[test]
    fn the_largest_team_loads_with_the_robot_model() {
        let dir = scratch("largest");
        let out = dir.join("largest.ron");
        write(&Spec::new(MAX_ROBOTS, None, 1).expect("spec"), &out).expect("write");
        let s = kin::Scenario::load(&out).unwrap_or_else(|e| panic!("{MAX_ROBOTS} robots: {e}"));
        assert_eq!(s.problem().robots.len(), MAX_ROBOTS);
        assert!(Spec::new(MAX_ROBOTS + 1, None, 1).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The committed fixtures are what their header's command writes.
    #[test]
    fn committed_fixtures_are_up_to_date() {
        for (n, goal) in [(6, false), (10, false), (6, true), (10, true)] {
            let name = format!("fixtures/scale{n}{}.ron", if goal { "_goal" } else { "" });
            let path = workspace_root().join(&name);
            let committed = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let spec = Spec {
                goal,
                ..Spec::new(n, None, 1).expect("spec")
            };
            let (fresh, _) = text(&spec, "robots/mobile_panda.urdf", &name);
            assert!(
                fresh == committed,
                "{name} is stale: run `{}`",
                spec.command(&name)
            );
        }
    }

    /// `--goal` states the task the task plan carries out: each box's goal region is where the
    /// plan leaves it, and the file needs a task plan.
    #[test]
    fn the_goal_version_is_the_task_plans_end_state() {
        let dir = scratch("goal");
        for (n, seed) in [(1, 1), (4, 2), (7, 3)] {
            let spec = Spec::new(n, None, seed).expect("spec");
            let (plan, goal) = (dir.join(format!("p{n}.ron")), dir.join(format!("g{n}.ron")));
            write(&spec, &plan).expect("write the plan");
            write(&Spec { goal: true, ..spec }, &goal).expect("write the goal");
            let planned = hcsp_core::Problem::load(&plan).expect("the plan loads");
            let stated = hcsp_core::Problem::load(&goal).expect("the goal loads");
            assert!(stated.needs_task_plan() && !planned.needs_task_plan());
            let wanted = stated.goal.as_ref().expect("a goal");
            for (m, w) in planned.final_regions().into_iter().enumerate() {
                let m = hcsp_core::MovableId::new(m);
                assert_eq!(
                    wanted.regions_of(m),
                    Some(&[w][..]),
                    "{n} robots, box {m:?}"
                );
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The rules the layout promises: starts apart and clear of the furniture,
    /// boxes well inside their tables and apart, tables off the walls.
    #[test]
    fn layouts_keep_their_clearances() {
        for n in 1..=12 {
            for seed in 1..=5 {
                let spec = Spec::new(n, None, seed).expect("spec");
                let l = Layout::new(&spec);
                let xy = |p: [f64; 3]| [p[0], p[1]];
                for (i, a) in l.robots.iter().enumerate() {
                    for b in &l.robots[i + 1..] {
                        assert!(dist(xy(a.start), xy(b.start)) >= 1.2, "{n}/{seed}");
                    }
                    for f in &l.fixed[l.walls..] {
                        // 1.4 m (along y) from any table's or shelf's edge: beyond its approach band.
                        assert!(
                            (a.start[1] - f.at[1]).abs() - f.half[1] >= 1.4,
                            "{n}/{seed}: {} near {}",
                            a.name,
                            f.name
                        );
                    }
                    assert!(
                        a.start[0].abs() <= l.half[0] - 0.3 && a.start[1].abs() <= l.half[1] - 0.3
                    );
                }
                for (i, m) in l.items.iter().enumerate() {
                    let f = &l.fixed[l.regions[m.region].on];
                    assert!((m.at[0] - f.at[0]).abs() + BOX_HALF[0] <= f.half[0] - 0.05);
                    assert!((m.at[1] - f.at[1]).abs() + BOX_HALF[1] <= f.half[1] - 0.05);
                    for o in &l.items[i + 1..] {
                        let gap_x = (m.at[0] - o.at[0]).abs() - 2.0 * BOX_HALF[0];
                        let gap_y = (m.at[1] - o.at[1]).abs() - 2.0 * BOX_HALF[1];
                        assert!(
                            gap_x >= 0.1 || gap_y >= 0.1,
                            "{n}/{seed}: {} {}",
                            m.name,
                            o.name
                        );
                    }
                }
                assert_eq!(l.tables.len(), 2 * n.div_ceil(2));
                for &t in &l.tables {
                    let f = &l.fixed[l.regions[t].on];
                    assert!((l.half[1] - (f.at[1].abs() + f.half[1]) - TABLE_GAP).abs() < 1e-9);
                }
                assert_eq!(l.handovers.len(), n / 3, "{n}/{seed}");
            }
        }
    }

    #[test]
    fn numbers_and_paths_are_written_as_the_fixtures_write_them() {
        assert_eq!(num(0.6), "0.6");
        assert_eq!(num(-3.0), "-3.0");
        assert_eq!(num(-0.00001), "0.0");
        assert_eq!(num(1.23456), "1.2346");
        assert_eq!(
            relative(
                Path::new("/w/fixtures/robots/m.urdf"),
                Path::new("/w/target/e/p")
            ),
            "../../../fixtures/robots/m.urdf"
        );
        assert_eq!(
            relative(
                Path::new("/w/fixtures/robots/m.urdf"),
                Path::new("/w/fixtures")
            ),
            "robots/m.urdf"
        );
    }
}
