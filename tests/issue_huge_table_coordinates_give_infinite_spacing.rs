//! Regression (found by tests/fuzz_inputs.rs): a node table with a finite but huge
//! coordinate (x = 7.25e195 nm) was accepted with spacing = mean segment length = inf, since
//! |Δx|² overflows; every node volume and mass would then be infinite. It is now refused,
//! naming the file.

use std::path::Path;

#[test]
fn huge_finite_coordinates_are_refused_naming_the_file() {
    for x in ["7.250009253110881e195", "1e200", "1.7e308"] {
        let text = format!("fibre,x,y,z\n0,0,0,0\n0,{x},0,0\n");
        let e = perinet::network::table::parse(&text, Path::new("t.csv"), None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv: the mean segment length is inf nm: coordinates too large to compute with"
        );
    }
    // Large but measurable coordinates are fine.
    let net = perinet::network::table::parse(
        "fibre,x,y,z\n0,0,0,0\n0,1e150,0,0\n",
        Path::new("t.csv"),
        None,
    )
    .unwrap();
    assert_eq!(net.spacing, 1e150);
}
