"""Layer 6: run folders and bundles as data: every run-folder file name and reader (run_folder),
runs as tidy DataFrames (tables), their integrity, and the Parquet bundles. pandas starts here."""
