//! Times the engine's expansion of a model source file (parse, check, derive, schedule, emit),
//! as the proc macro runs it: `cargo run --release -p wip-derive-core --example expand_time --
//! models/src/spatial_chain.rs`. Prints the median of several runs. (The criterion benches in
//! `benches/` measure the same thing with statistics; this is the quick look.)
//!
//! `-- --chain N` times the N-link spatial chain of `tests/chain_source.rs` instead of a file, and
//! `-- --chain N --print` prints its source (what `scripts/budgets.sh` builds).

use std::time::Instant;

include!("../../../tests/chain_source.rs");

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (path, source) = if args.first().is_some_and(|a| a == "--chain") {
        let n: usize = match args.get(1).and_then(|a| a.parse().ok()) {
            Some(n) if (1..=64).contains(&n) => n,
            _ => {
                eprintln!("error: --chain takes a number of links from 1 to 64");
                std::process::exit(2);
            }
        };
        let source = chain_source(&format!("Chain{n}"), n);
        if args.get(2).is_some_and(|a| a == "--print") {
            print!("{source}");
            return;
        }
        (format!("chain {n}"), source)
    } else {
        let path = args.first().cloned().unwrap_or_else(|| "models/src/spatial_chain.rs".into());
        match std::fs::read_to_string(&path) {
            Ok(s) => (path, s),
            Err(e) => {
                eprintln!("error: cannot read {path}: {e}");
                std::process::exit(2);
            }
        }
    };
    let inputs = match wip_derive_core::inspect::models_in_source(&source) {
        Ok(inputs) => inputs,
        Err(e) => {
            let at = e.span().start();
            eprintln!("error: {path}:{}:{}: does not parse: {e}", at.line, at.column + 1);
            std::process::exit(2);
        }
    };
    if inputs.is_empty() {
        eprintln!("error: no struct with #[model(...)] in {path}");
        std::process::exit(2);
    }
    if std::env::var_os("WIP_PRINT").is_some() {
        for input in &inputs {
            println!("{}", wip_derive_core::expand(input));
        }
        return;
    }
    for input in &inputs {
        let mut times = Vec::new();
        let mut size = 0;
        for _ in 0..7 {
            let t = Instant::now();
            let tokens = wip_derive_core::expand(input);
            times.push(t.elapsed().as_secs_f64());
            size = tokens.to_string().len();
        }
        times.sort_by(f64::total_cmp);
        // One more run, stage by stage.
        let stages = wip_derive_core::check::from_derive_input(input).ok().map(|model| {
            let t = Instant::now();
            let derived = wip_derive_core::dynamics::derive(&model);
            let t_derive = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let plan = derived.as_ref().ok().map(wip_derive_core::plan::plan);
            let t_plan = t.elapsed().as_secs_f64();
            let t = Instant::now();
            if let (Ok(d), Some(p)) = (&derived, &plan) {
                let _ = wip_derive_core::emit::emit(&model, d, p);
                if std::env::var_os("WIP_OPS").is_some() {
                    for f in &p.functions {
                        let program = match &f.body {
                            wip_derive_core::plan::Body::Program { instrs, .. } => instrs.len(),
                            wip_derive_core::plan::Body::Composed(_) => 0,
                        };
                        println!(
                            "  {:<28} {:<40} {:>7} mul {:>7} add {:>5} trig {:>7} instructions",
                            f.name,
                            f.form.describe(),
                            f.ops.mul,
                            f.ops.add,
                            f.ops.trig,
                            program
                        );
                    }
                }
            }
            (t_derive, t_plan, t.elapsed().as_secs_f64())
        });
        if let Some((a, b, c)) = stages {
            println!(
                "  stages: derive {:.1} ms, plan {:.1} ms, emit {:.1} ms",
                a * 1e3,
                b * 1e3,
                c * 1e3
            );
        }
        println!(
            "{}: median {:.1} ms over 7 runs (min {:.1}, max {:.1}), {} bytes of tokens",
            input.ident,
            times[3] * 1e3,
            times[0] * 1e3,
            times[6] * 1e3,
            size
        );
    }
}
