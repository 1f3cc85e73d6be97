# Thresholds read in the text of goc-fdr-paper.tex, Sec. V-F (Fig. "adaptive offloading").
# The paper does not state the point-cloud payload behind them.
source: goc-fdr-paper.tex, Sec. V-F, Fig. "Effectiveness of our proposed adaptive offloading scheme"
thresholds: {B1: 12.2 MHz, B2: 220 MHz}
