//! The node table written (`perinet generate --out FILE.csv`); the reader is
//! `network::table`.

use crate::network::Network;

/// The node table of a network as CSV text.
pub fn to_csv(net: &Network) -> String {
    let mut s = String::from("fibre,x,y,z\n");
    for (i, p) in net.x0.iter().enumerate() {
        s.push_str(&format!("{},{:?},{:?},{:?}\n", net.fibre[i], p.x, p.y, p.z));
    }
    s
}
