; Shared macros of the preprocessed example (included by tinted.psh).
#define TINT        c1
#define MODULATE(d, a, b)   mul d, a, b
#define BIASED(r)   r##_bx2
