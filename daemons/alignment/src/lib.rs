//! Initial alignment of the strapdown INS (issue 6): the system finds its own
//! heading at the quay (gyrocompassing on a swaying base) and at sea (GNSS).
