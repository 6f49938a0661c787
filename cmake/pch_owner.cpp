// Copyright (c) 2026 The vo authors. BSD-3-Clause.
// The translation unit that owns a precompiled header (cmake/VoHelpers.cmake,
// vo_add_pch_owners); it is compiled but never linked into anything.
