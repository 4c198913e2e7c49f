//! Verification cases of the fluid solver against theory (SPEC §5). Each returns a
//! [`Report`](quicksand_report::Report); the binary prints it.

pub mod coexistence;
pub mod gas_bubble;
pub mod laplace;
pub mod poiseuille;
pub mod pressure_tensor;
pub mod taylor_green;

/// Runs `$body` with the type alias `$L` bound to the lattice of `$kind`.
#[macro_export]
macro_rules! with_lattice {
    ($kind:expr, $L:ident => $body:expr) => {
        match $kind {
            $crate::LatticeKind::D3Q15 => {
                type $L = $crate::D3Q15;
                $body
            }
            $crate::LatticeKind::D3Q19 => {
                type $L = $crate::D3Q19;
                $body
            }
            $crate::LatticeKind::D3Q27 => {
                type $L = $crate::D3Q27;
                $body
            }
        }
    };
}

/// Runs `$body` with the type alias `$T` bound to the storage type of `$precision`
/// (a [`crate::Precision`]).
#[macro_export]
macro_rules! with_real {
    ($precision:expr, $T:ident => $body:expr) => {
        match $precision {
            $crate::Precision::F32 => {
                type $T = f32;
                $body
            }
            $crate::Precision::F64 => {
                type $T = f64;
                $body
            }
        }
    };
}
