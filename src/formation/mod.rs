//! Formation control by two virtual leaders (paper §2).
