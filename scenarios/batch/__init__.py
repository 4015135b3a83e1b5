"""Many recordings, or a sweep over a scenario's keys, run on a Dask cluster: what a batch is
made of, the engine that keeps each result as it ends, the table and the fleet's trends."""
