//! The whole chain, case → fields → cells → nodes → triangles → quads → report.
