use itersteer::mtc::*;
fn main() {
    let r = paper_example(1, 0.01).unwrap();
    for _ in 0..20 {
        let p = plan(&r, &PlannerSettings::default()).unwrap();
        assert_eq!(p.kf_star, 538);
    }
}
