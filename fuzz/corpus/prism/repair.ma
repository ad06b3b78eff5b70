// A machine that wears out and fails at exponential rates; on failure the operator
// chooses at once (immediate, probabilistic choices) between a quick patch and a
// full overhaul. A Markov automaton in Storm's PRISM extension, written for kobuchi's
// examples (public domain).
ma

const int W = 3; // wear levels before failure

module machine
  wear : [0..W] init 0;
  broken : bool init false;
  overhauls : [0..2] init 0;

  <> !broken & wear<W -> 1.0 : (wear'=wear+1) + 0.2 : (broken'=true);
  <> !broken & wear=W -> 2.0 : (broken'=true);
  // Immediate decisions when broken.
  [patch]    broken -> 0.7 : (broken'=false) + 0.3 : (broken'=false) & (wear'=W);
  [overhaul] broken & overhauls<2 -> 1 : (broken'=false) & (wear'=0) & (overhauls'=overhauls+1);
endmodule

label "worn" = wear=W;
label "broken" = broken;
label "spent" = overhauls=2;

rewards "repairs"
  [patch] true : 1;
  [overhaul] true : 5;
endrewards
