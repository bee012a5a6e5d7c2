//! What people run on the tables and the records: checking a bridge ([`assess`]), checking a
//! table against fresh simulations ([`verify`]), the sensitivity of the table to the model's
//! choices ([`sensitivity`]), and the firmware evaluator on the host ([`replay`], [`decode`]).

pub mod assess;
pub mod decode;
pub mod listen;
pub mod replay;
pub mod replot;
pub mod sensitivity;
pub mod verify;
