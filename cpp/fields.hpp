// The field lists of the typed structs that cross to Python.
//
// A concept's parameter (or state) struct is declared once, as a list
//   #define HIC_X_FIELDS(FIELD, ARRAY)
//     FIELD(type, name, default, "doc")  a scalar member
//     ARRAY(type, name, size, "doc")     a fixed array member, zero-initialised
// because that one list gives three things that must agree: the C++ struct
// (HIC_DECLARE_FIELDS below), its nanobind class (HIC_BIND_FIELDS in
// step_bindings.cpp: a def_rw per scalar, a numpy view per array, and
// FIELDS, the names in order) and the Python names that
// hic.control.backends.native fills by name. Adding an option is one line
// of the list; nothing else in C++ repeats it.
#pragma once

#define HIC_DECLARE_FIELD_(type, name, init, doc) type name = init;
#define HIC_DECLARE_ARRAY_(type, name, size, doc) type name[size] = {};
// The members of the struct whose field list is LIST.
#define HIC_DECLARE_FIELDS(LIST) LIST(HIC_DECLARE_FIELD_, HIC_DECLARE_ARRAY_)
