//! Every integrator of the registry on every problem of the public gallery
//! (`integrators::testing`), at the harness's accuracy settings: the cost of reaching the
//! gallery's error bounds. `cargo bench --bench integrator_gallery`.

use criterion::{criterion_group, criterion_main, Criterion};
use integrators::testing::gallery;
use integrators::{registry, IntegratorOptions};

fn bench_gallery(c: &mut Criterion) {
    let problems = gallery();
    for entry in registry() {
        let integ = (entry.build)();
        let mut group = c.benchmark_group(entry.name);
        for p in &problems {
            let options = IntegratorOptions {
                dt: p.h_accurate,
                rtol: p.rtol_accurate,
                atol: p.rtol_accurate * 1e-2,
                iterate_short_delays: p.iterate_short_delays,
                first_step: if integ.is_adaptive() {
                    None
                } else {
                    Some(p.h_accurate)
                },
                ..IntegratorOptions::default()
            };
            let history = (p.history)();
            group.bench_function(p.name, |b| {
                b.iter(|| {
                    integ
                        .integrate(p.system.as_ref(), &history, p.t0, p.t_end, &options)
                        .expect("the harness's settings")
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_gallery);
criterion_main!(benches);
