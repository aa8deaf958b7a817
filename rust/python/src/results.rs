//! Typed result classes: frozen, read-only attributes, picklable (a sweep's points travel back
//! from worker processes). `result_class!` declares one: the struct, a constructor taking every
//! field in order, and `__reduce__` (the class and its fields).

macro_rules! result_class {
    (
        $(#[$meta:meta])*
        $name:ident {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[pyclass(frozen, get_all, module = "mrrotor._core")]
        #[allow(non_snake_case)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty ),*
        }

        #[pymethods]
        impl $name {
            #[new]
            #[allow(non_snake_case, clippy::too_many_arguments)]
            fn __new__($($field: $ty),*) -> Self {
                Self { $($field),* }
            }

            /// (class, fields): a result pickles with its fields.
            #[allow(clippy::type_complexity)]
            fn __reduce__<'py>(
                slf: &pyo3::Bound<'py, Self>,
            ) -> pyo3::PyResult<(
                pyo3::Bound<'py, pyo3::types::PyType>,
                pyo3::Bound<'py, pyo3::types::PyTuple>,
            )> {
                use pyo3::types::PyAnyMethods;
                let fields = [$(slf.getattr(stringify!($field))?),*];
                Ok((slf.get_type(), pyo3::types::PyTuple::new(slf.py(), fields)?))
            }
        }
    };
}

pub(crate) use result_class;
