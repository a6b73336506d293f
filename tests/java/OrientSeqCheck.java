// Java LCM (the stack lcm-spy runs on) receiving ht.orient_t: counts messages,
// undecodable ones, and gaps in each channel's seq. Prints one JSON line.
// usage: java -cp lcm.jar:ht_types.jar OrientSeqCheck.java URL COUNT TIMEOUT_MS
// After the line it keeps its socket open (not reading) until stdin closes, so that the caller
// can read the socket's kernel drop counter (/proc/net/udp6) for exactly what it received.
import java.util.HashMap;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;

public class OrientSeqCheck implements LCMSubscriber {
    private final HashMap<String, Long> last = new HashMap<>();
    int n, bad;
    long gaps;

    public synchronized void messageReceived(LCM lcm, String channel, LCMDataInputStream ins) {
        try {
            ht.orient_t m = new ht.orient_t(ins);
            Long prev = last.put(channel, m.seq);
            if (prev != null && m.seq != prev + 1)
                gaps += Math.abs(m.seq - prev - 1);
            n++;
            notifyAll();
        } catch (Exception e) {
            bad++;
        }
    }

    public static void main(String[] args) throws Exception {
        LCM lcm = new LCM(args[0]);
        int want = Integer.parseInt(args[1]);
        long deadline = System.currentTimeMillis() + Long.parseLong(args[2]);
        OrientSeqCheck c = new OrientSeqCheck();
        lcm.subscribe("ORIENT_.*", c);
        synchronized (c) {
            while (c.n < want && System.currentTimeMillis() < deadline)
                c.wait(100);
            System.out.println("{\"received\": " + c.n + ", \"undecodable\": " + c.bad + ", \"seq_gaps\": " + c.gaps
                               + ", \"channels\": " + c.last.size() + "}");
            System.out.flush();
        }
        try {
            while (System.in.read() >= 0) {
            }
        } catch (java.io.IOException e) {
        }
        System.exit(0);
    }
}
